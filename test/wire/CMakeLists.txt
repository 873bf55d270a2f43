# The wire protocols (P2OS, LMS200), the simulator's serial devices and p2at_bridge's logic with
# no bus (wire_tests); p2at_bridge against p2at_sim --serial-pty over pseudo-terminals and LCM in
# wire_bus_tests, every case of which runs inside tools/netns-run.
add_executable(wire_tests test_wire.cc)
target_link_libraries(wire_tests PRIVATE dbhg::wire dbhg::sim dbhg_bridge dbhg_catch_main)
target_compile_definitions(wire_tests PRIVATE DBHG_WORLDS_DIR="${PROJECT_SOURCE_DIR}/sim_ode/worlds")
dbhg_target_warnings(wire_tests)
catch_discover_tests(wire_tests TEST_PREFIX "wire." PROPERTIES LABELS "wire" TIMEOUT 60)

add_executable(wire_bus_tests test_wire_bus.cc)
target_link_libraries(wire_bus_tests PRIVATE dbhg::process dbhg::bus dbhg::wire dbhg_catch_main)
target_include_directories(wire_bus_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(wire_bus_tests PRIVATE
  DBHG_WORLDS_DIR="${PROJECT_SOURCE_DIR}/sim_ode/worlds"
  DBHG_WIRE_RUNS_DIR="${CMAKE_CURRENT_BINARY_DIR}/runs"
  P2AT_SIM_PATH="$<TARGET_FILE:p2at_sim>"
  P2AT_BRIDGE_PATH="$<TARGET_FILE:p2at_bridge>")
add_dependencies(wire_bus_tests p2at_sim p2at_bridge)
dbhg_target_warnings(wire_bus_tests)
foreach(tag IN ITEMS bridge cli)
  add_test(NAME wire.bus_${tag}
    COMMAND ${DBHG_NETNS_RUN} $<TARGET_FILE:wire_bus_tests> "[${tag}]" --warn NoTests)
  set_tests_properties(wire.bus_${tag} PROPERTIES LABELS "wire;netns" TIMEOUT 120)
endforeach()
