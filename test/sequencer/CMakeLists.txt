# Sequencer layer: one Catch2 executable. Planner side: library, planner, arbitration,
# validation, dbhg_plan. (The executive's test files are added to the same list.)
add_executable(sequencer_tests
  test_library.cc
  test_planner.cc
  test_arbitration.cc
  test_validation.cc
  test_dbhg_plan.cc
  test_large_hierarchy.cc
  test_validation_arbiters.cc
  test_objectives.cc
  test_json_output.cc)
# The controller library too: the large-hierarchy test hands the planner's result to it.
target_link_libraries(sequencer_tests PRIVATE dbhg::sequencer dbhg::controller dbhg::json dbhg_catch_main)
target_compile_definitions(sequencer_tests PRIVATE
  DBHG_SEQ_FIXTURES="${DBHG_FIXTURES_DIR}/sequencer"
  DBHG_PLAN_EXE="$<TARGET_FILE:dbhg_plan>"
  DBHG_SHIPPED_LIBRARY="${PROJECT_SOURCE_DIR}/behaviors/lib.yaml"
  DBHG_PLANS_DIR="${PROJECT_SOURCE_DIR}/tools/plans")
add_dependencies(sequencer_tests dbhg_plan)
dbhg_target_warnings(sequencer_tests)
catch_discover_tests(sequencer_tests PROPERTIES LABELS sequencer)

# The plan benchmark (tools/bench --only plan runs it): last stdout line is the JSON figures.
add_executable(bench_plan bench_plan.cc)
target_link_libraries(bench_plan PRIVATE dbhg::sequencer dbhg::cli dbhg::json)
target_include_directories(bench_plan PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bench_plan PRIVATE
  DBHG_SEQ_FIXTURES="${DBHG_FIXTURES_DIR}/sequencer")
dbhg_target_warnings(bench_plan)

# Executive side: Resource Manager, the executive's life cycle through --script timelines,
# LCM conversions, and dbhg_sequencer's command line (same executable, label sequencer).
target_sources(sequencer_tests PRIVATE
  test_executive.cc
  test_executive_msg.cc
  test_status_fit.cc
  test_resource_manager.cc
  test_script.cc)
target_compile_definitions(sequencer_tests PRIVATE
  DBHG_SEQUENCER_EXE="$<TARGET_FILE:dbhg_sequencer>")
add_dependencies(sequencer_tests dbhg_sequencer)

# Integration over the real bus in a private network namespace: dbhg_sequencer as a child,
# against a scripted deliberator, controller and power board.
add_executable(it_sequencer_bus it_sequencer_bus.cc)
target_link_libraries(it_sequencer_bus PRIVATE dbhg::process dbhg::bus)
dbhg_target_warnings(it_sequencer_bus)
add_test(NAME sequencer_it_bus
  COMMAND ${DBHG_NETNS_RUN} $<TARGET_FILE:it_sequencer_bus> $<TARGET_FILE:dbhg_sequencer>
          ${DBHG_FIXTURES_DIR}/sequencer/scripts/lib.yaml)
set_tests_properties(sequencer_it_bus PROPERTIES LABELS "sequencer;netns" TIMEOUT 120)

# dbhg_sequencer --journal: its reading of a torn journal and its replay (sources of the process).
add_executable(sequencer_journal_tests test_journal.cc
               ${PROJECT_SOURCE_DIR}/sequencer/apps/journal.cc
               ${PROJECT_SOURCE_DIR}/sequencer/apps/sequencer_node.cc)
target_link_libraries(sequencer_journal_tests PRIVATE dbhg::sequencer dbhg::bus dbhg_catch_main)
target_include_directories(sequencer_journal_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(sequencer_journal_tests PRIVATE
  DBHG_SEQ_FIXTURES="${DBHG_FIXTURES_DIR}/sequencer")
dbhg_target_warnings(sequencer_journal_tests)
catch_discover_tests(sequencer_journal_tests PROPERTIES LABELS sequencer)
