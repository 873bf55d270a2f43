# The deliberator: plan loading, the power MDP, strategies and the mission with no bus; the
# process over real LCM (inside tools/netns-run) against a scripted fake sequencer.
add_executable(deliberator_tests
  test_plan.cc
  test_power_mdp.cc
  test_mission.cc
  test_process.cc)
target_link_libraries(deliberator_tests PRIVATE dbhg::process dbhg::deliberator dbhg::bus dbhg::json
  dbhg_catch_main)
target_compile_definitions(deliberator_tests PRIVATE
  DBHG_COLLECT_PLAN="${PROJECT_SOURCE_DIR}/tools/plans/collect.yaml"
  DBHG_COLLECT_ONE_PLAN="${PROJECT_SOURCE_DIR}/tools/plans/collect_one.yaml"
  DBHG_DELIBERATOR_EXE="$<TARGET_FILE:dbhg_deliberator>")
add_dependencies(deliberator_tests dbhg_deliberator)
dbhg_target_warnings(deliberator_tests)

# Everything but the bus tests, one ctest entry per test case.
catch_discover_tests(deliberator_tests TEST_SPEC "~[bus]" TEST_PREFIX "deliberator."
  PROPERTIES LABELS "deliberator")

# The bus tests start the deliberator beside this process: private network namespace.
foreach(name
    "bus: predictive collection decides again after a FAILED and completes"
    "bus: strict gets stuck at the second target and reports the mission failed"
    "bus: with no sequencer the deliberator gives up by itself")
  add_test(NAME "deliberator.${name}"
    COMMAND ${DBHG_NETNS_RUN} $<TARGET_FILE:deliberator_tests> "${name}")
  set_tests_properties("deliberator.${name}" PROPERTIES
    LABELS "deliberator;netns" TIMEOUT 90)
endforeach()
