# Simulator layer: the plain Simulator (no bus, no clock) in sim_tests; p2at_sim over LCM in
# sim_bus_tests, every case of which starts processes and runs inside tools/netns-run.
add_executable(sim_tests test_sim.cc test_sensor_faults.cc)
target_link_libraries(sim_tests PRIVATE dbhg::sim dbhg::bus dbhg_catch_main)
target_compile_definitions(sim_tests PRIVATE DBHG_WORLDS_DIR="${PROJECT_SOURCE_DIR}/sim_ode/worlds")
dbhg_target_warnings(sim_tests)
catch_discover_tests(sim_tests TEST_PREFIX "sim." PROPERTIES LABELS "sim" TIMEOUT 120)

# Multi-process cases: one ctest test each, run inside a private network namespace.
add_executable(sim_bus_tests test_sim_bus.cc)
target_link_libraries(sim_bus_tests PRIVATE dbhg::process dbhg::bus dbhg_catch_main)
target_compile_definitions(sim_bus_tests PRIVATE
  DBHG_WORLDS_DIR="${PROJECT_SOURCE_DIR}/sim_ode/worlds"
  P2AT_SIM_PATH="$<TARGET_FILE:p2at_sim>"
  P2AT_DRIVE_PATH="$<TARGET_FILE:p2at_drive>")
add_dependencies(sim_bus_tests p2at_sim p2at_drive)
dbhg_target_warnings(sim_bus_tests)
# Selected by tag; --warn NoTests makes a spec that matches nothing fail.
foreach(tag IN ITEMS lockstep devices realtime)
  add_test(NAME sim.bus_${tag} COMMAND ${DBHG_NETNS_RUN} $<TARGET_FILE:sim_bus_tests> "[${tag}]" --warn NoTests)
  set_tests_properties(sim.bus_${tag} PROPERTIES LABELS "sim;netns" TIMEOUT 180)
endforeach()
add_test(NAME sim.p2at_sim_command_line COMMAND sim_bus_tests "[cli]" --warn NoTests)
set_tests_properties(sim.p2at_sim_command_line PROPERTIES LABELS "sim" TIMEOUT 60)

# bench_sim: the simulator alone on the power world (tools/bench --only sim).
add_executable(bench_sim bench_sim.cc)
target_link_libraries(bench_sim PRIVATE dbhg::sim dbhg::bus dbhg::cli dbhg::json)
target_compile_definitions(bench_sim PRIVATE DBHG_WORLDS_DIR="${PROJECT_SOURCE_DIR}/sim_ode/worlds")
dbhg_target_warnings(bench_sim)

# A run to a picture: p2at_sim --log, sim_log_extract, tools/plot_run.py (two processes: netns).
add_test(NAME sim.plot_run_draws_a_run
  COMMAND ${DBHG_NETNS_RUN} ${CMAKE_CURRENT_SOURCE_DIR}/plot_test.sh $<TARGET_FILE:p2at_sim>
          $<TARGET_FILE:p2at_drive> $<TARGET_FILE:sim_log_extract> ${PROJECT_SOURCE_DIR}/tools/plot_run.py
          ${PROJECT_SOURCE_DIR}/sim_ode/worlds/power.yaml)
set_tests_properties(sim.plot_run_draws_a_run PROPERTIES LABELS "sim;netns" TIMEOUT 120)
