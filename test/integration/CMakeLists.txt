# Integration: the whole stack over the real bus, as separate processes in lockstep, each case
# inside tools/netns-run (labels integration;netns). stack.{h,cc} starts the processes through
# tools/launch (the start order dbhg_launch runs) and records the bus; bench_stack uses it too.
set(integration_exes p2at_sim ubf_controller dbhg_sequencer dbhg_deliberator dbhg_recorder
  dbhg_launch p2at_bridge)

add_library(dbhg_integration_stack STATIC stack.cc)
target_link_libraries(dbhg_integration_stack PUBLIC dbhg_launch_lib dbhg::bus)
target_include_directories(dbhg_integration_stack PUBLIC ${PROJECT_SOURCE_DIR})
dbhg_target_warnings(dbhg_integration_stack)

add_executable(integration_tests test_integration.cc)
target_link_libraries(integration_tests PRIVATE dbhg_integration_stack yaml-cpp dbhg_catch_main)
target_compile_definitions(integration_tests PRIVATE
  DBHG_INTEGRATION_FIXTURES="${DBHG_FIXTURES_DIR}/integration"
  DBHG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DBHG_INTEGRATION_RUNS_DIR="${CMAKE_CURRENT_BINARY_DIR}/runs"
  DBHG_CONFIGURED_BUILD_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(integration_tests ${integration_exes})
dbhg_target_warnings(integration_tests)

# One ctest test per case, each in its own namespace; --warn NoTests fails a tag matching nothing.
# integration.vfh holds behaviors/vfh.yaml to VFH serving Deliver (no code change).
foreach(tag IN ITEMS collect laser_loss vfh run_trial bridge)
  add_test(NAME integration.${tag}
    COMMAND ${DBHG_NETNS_RUN} $<TARGET_FILE:integration_tests> "[${tag}]" --warn NoTests)
  set_tests_properties(integration.${tag} PROPERTIES LABELS "integration;netns" TIMEOUT 180)
endforeach()

# dbhg_launch: nothing survives its SIGKILL, a silent controller is named within the limit, a
# missing executable fails before anything starts.
add_executable(launch_tests test_launch.cc)
target_link_libraries(launch_tests PRIVATE dbhg::process dbhg_catch_main)
target_compile_definitions(launch_tests PRIVATE
  DBHG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DBHG_LAUNCH_EXE="$<TARGET_FILE:dbhg_launch>"
  DBHG_INTEGRATION_RUNS_DIR="${CMAKE_CURRENT_BINARY_DIR}/runs")
add_dependencies(launch_tests ${integration_exes})
dbhg_target_warnings(launch_tests)
add_test(NAME integration.launch
  COMMAND ${DBHG_NETNS_RUN} $<TARGET_FILE:launch_tests> "[launch]" --warn NoTests)
set_tests_properties(integration.launch PROPERTIES LABELS "integration;netns" TIMEOUT 240)

# bench_stack: the power scenario over LCM with all five processes (tools/bench --only stack).
add_executable(bench_stack bench_stack.cc)
target_link_libraries(bench_stack PRIVATE dbhg_integration_stack dbhg::cli dbhg::json)
target_compile_definitions(bench_stack PRIVATE DBHG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(bench_stack ${integration_exes})
dbhg_target_warnings(bench_stack)

# Determinism: the same seed gives the same messages on every channel, also under CPU load.
add_test(NAME integration.determinism
  COMMAND ${DBHG_NETNS_RUN} ${CMAKE_CURRENT_SOURCE_DIR}/determinism_test.sh ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR})
set_tests_properties(integration.determinism PROPERTIES LABELS "integration;netns" TIMEOUT 300)

# Replay: a recorded trial's inputs into a fresh sequencer and controller reproduce its outputs.
add_test(NAME integration.replay
  COMMAND ${DBHG_NETNS_RUN} ${CMAKE_CURRENT_SOURCE_DIR}/replay_test.sh ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR})
set_tests_properties(integration.replay PROPERTIES LABELS "integration;netns" TIMEOUT 240)

# Authentication (docs/SECURITY.md): 0600 key files, authenticated lockstep trials reproducible.
add_test(NAME integration.auth_trial
  COMMAND ${DBHG_NETNS_RUN} ${CMAKE_CURRENT_SOURCE_DIR}/auth_trial_test.sh ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR})
set_tests_properties(integration.auth_trial PROPERTIES LABELS "integration;netns" TIMEOUT 300)
# A fleet on one bus: two stacks (--robot a, --robot b) in lockstep at once, each with the same
# messages and files as alone; a robot-less recorder hears exactly both robots' channels.
add_test(NAME integration.fleet
  COMMAND ${DBHG_NETNS_RUN} ${CMAKE_CURRENT_SOURCE_DIR}/fleet_test.sh ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR})
set_tests_properties(integration.fleet PROPERTIES LABELS "integration;netns" TIMEOUT 300)
