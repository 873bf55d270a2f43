# What every layer shares (common/): the one YAML error format, checked through every loader.
add_executable(common_tests test_yaml_reader.cc)
target_link_libraries(common_tests PRIVATE dbhg::yaml dbhg::objectives dbhg::sequencer dbhg::sim
  dbhg::deliberator dbhg_catch_main)
dbhg_target_warnings(common_tests)
catch_discover_tests(common_tests TEST_PREFIX "common." PROPERTIES LABELS "common")
