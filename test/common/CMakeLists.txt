# What every layer shares (common/): the one YAML error format, checked through every loader.
add_executable(common_tests test_yaml_reader.cc)
target_link_libraries(common_tests PRIVATE dbhg::yaml dbhg::objectives dbhg::sequencer dbhg::sim
  dbhg::deliberator dbhg_catch_main)
dbhg_target_warnings(common_tests)
catch_discover_tests(common_tests TEST_PREFIX "common." PROPERTIES LABELS "common")

# dbhg::process, the child-process class of every multi-process test, benchmark and launcher.
add_executable(process_tests test_process.cc)
target_link_libraries(process_tests PRIVATE dbhg::process dbhg_catch_main)
dbhg_target_warnings(process_tests)
catch_discover_tests(process_tests TEST_PREFIX "common." PROPERTIES LABELS "common")
