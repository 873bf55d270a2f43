# core/ and core/controller/ tests (label core), the zero-allocation proof (label alloc) and
# the controller benchmarks.
add_executable(test_core arbiters_test.cc hierarchy_test.cc latency_histogram_test.cc
                         phase_profile_test.cc)
target_link_libraries(test_core PRIVATE dbhg::core dbhg::json dbhg_catch_main)
dbhg_target_warnings(test_core)
catch_discover_tests(test_core TEST_PREFIX "core: " PROPERTIES LABELS core)

add_executable(test_controller controller_test.cc laser_odometry_test.cc scan_map_test.cc
                               wall_heading_test.cc)
target_link_libraries(test_controller PRIVATE dbhg::controller dbhg_catch_main)
dbhg_target_warnings(test_controller)
catch_discover_tests(test_controller TEST_PREFIX "controller: " PROPERTIES LABELS core)

# Multi-process: ubf_controller over UDP, inside the private network namespace.
add_executable(test_controller_process controller_process_test.cc)
target_link_libraries(test_controller_process PRIVATE dbhg::process dbhg::controller
  dbhg_catch_main)
target_compile_definitions(test_controller_process PRIVATE DBHG_UBF_CONTROLLER="$<TARGET_FILE:ubf_controller>")
add_dependencies(test_controller_process ubf_controller)
dbhg_target_warnings(test_controller_process)
add_test(NAME core.controller_process COMMAND ${DBHG_NETNS_RUN} $<TARGET_FILE:test_controller_process>)
set_tests_properties(core.controller_process PROPERTIES LABELS "core;netns" TIMEOUT 120)

# The zero-allocation proof: replaces the allocator, so never under ASan or TSan (-LE alloc).
add_executable(test_core_alloc alloc_test.cc)
target_link_libraries(test_core_alloc PRIVATE dbhg::controller dbhg::behaviors dbhg_test_planned
                      dbhg_catch_main)
dbhg_target_warnings(test_core_alloc)
add_test(NAME core.zero_allocation COMMAND ${DBHG_NETNS_RUN} $<TARGET_FILE:test_core_alloc>)
set_tests_properties(core.zero_allocation PROPERTIES
  LABELS "core;alloc;netns" ENVIRONMENT "G_SLICE=always-malloc" TIMEOUT 180)

# Benchmarks (tools/bench runs them from a Release build; not ctest tests).
add_executable(bench_controller bench_controller.cc)
target_link_libraries(bench_controller PRIVATE dbhg::controller dbhg::behaviors dbhg_test_planned
  dbhg::cli)
dbhg_target_warnings(bench_controller)

add_executable(bench_lcm bench_lcm.cc)
target_link_libraries(bench_lcm PRIVATE dbhg::process dbhg::controller dbhg::cli)
target_compile_definitions(bench_lcm PRIVATE DBHG_UBF_CONTROLLER="$<TARGET_FILE:ubf_controller>")
add_dependencies(bench_lcm ubf_controller)
dbhg_target_warnings(bench_lcm)

# bench_rt: the real-time loop at 1 ms under stress-ng, without and with SCHED_FIFO.
add_executable(bench_rt bench_rt.cc)
target_link_libraries(bench_rt PRIVATE dbhg::process dbhg::controller dbhg::behaviors dbhg::cli
  Threads::Threads)
dbhg_target_warnings(bench_rt)
