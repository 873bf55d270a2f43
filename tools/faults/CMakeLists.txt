# tools/faults (the fault trials, docs/RELIABILITY.md): a listener that waits for a sim time.
add_executable(dbhg_sim_time_wait sim_time_wait.cc)
target_link_libraries(dbhg_sim_time_wait PRIVATE dbhg::bus dbhg::cli)
dbhg_target_warnings(dbhg_sim_time_wait)
