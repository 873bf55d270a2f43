# dbhg_linkemu: the impaired link of the two-host harness (tools/twohost-run).
add_executable(dbhg_linkemu linkemu.cc)
dbhg_target_warnings(dbhg_linkemu)
target_link_libraries(dbhg_linkemu PRIVATE dbhg::cli dbhg::json)
