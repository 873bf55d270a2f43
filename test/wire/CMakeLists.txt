# The wire protocols (P2OS, LMS200), the simulator's serial devices and p2at_bridge's logic with
# no bus (wire_tests); p2at_bridge against p2at_sim --serial-pty over pseudo-terminals and LCM in
# wire_bus_tests, every case of which runs inside tools/netns-run.
add_executable(wire_tests test_wire.cc)
target_link_libraries(wire_tests PRIVATE dbhg::wire dbhg::sim dbhg_bridge dbhg_catch_main)
target_compile_definitions(wire_tests PRIVATE DBHG_WORLDS_DIR="${PROJECT_SOURCE_DIR}/sim_ode/worlds")
dbhg_target_warnings(wire_tests)
catch_discover_tests(wire_tests TEST_PREFIX "wire." PROPERTIES LABELS "wire" TIMEOUT 60)
