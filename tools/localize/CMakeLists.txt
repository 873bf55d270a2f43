# tools/localize: the controller's localization replayed offline from a recorded run
# (docs/MISSIONS.md, "Localization, offline").
add_executable(dbhg_localize localize.cc)
target_link_libraries(dbhg_localize PRIVATE dbhg::controller dbhg::bus dbhg::cli dbhg::json)
dbhg_target_warnings(dbhg_localize)
