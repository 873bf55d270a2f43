# dbhg_recorder: records runs from the bus (experiments, demo, stack benchmark).
add_executable(dbhg_recorder recorder.cc)
target_link_libraries(dbhg_recorder PRIVATE dbhg::bus dbhg::hierarchy_codec dbhg::cli dbhg::json)
dbhg_target_warnings(dbhg_recorder)

add_executable(dbhg_lcmlog_compare lcmlog_compare.cc)
target_link_libraries(dbhg_lcmlog_compare PRIVATE dbhg::bus dbhg::cli)
dbhg_target_warnings(dbhg_lcmlog_compare)
