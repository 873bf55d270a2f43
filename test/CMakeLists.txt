# One Catch2 executable per layer; multi-process tests run inside tools/netns-run.

# The test sources themselves compile at -O0 in the default build (RelWithDebInfo) and under
# ASan+UBSan; the code under test keeps the build's flags (-O2 -g, or the sanitizer build's -O1),
# and the benchmarks keep them too (the loop at the end of this file). Catch2's macros make the
# test sources the slowest to optimize: on a clean clone's build-asan their compile time went
# from 1,043 s to 590 s (CPU, summed) with the suite's run time unchanged (469 of 469 in 160 s);
# in the default build test_input_checks.cc compiles in 10.9 s at -O0 -g against 18.1 s at
# -O2 -g (17 Dec 2026). .ci/run has 30 minutes on 2 cores.
set(DBHG_TEST_O0 OFF)
if(DBHG_SANITIZE OR CMAKE_BUILD_TYPE STREQUAL "RelWithDebInfo")
  set(DBHG_TEST_O0 ON)
  add_compile_options(-O0)
endif()
set(DBHG_NETNS_RUN ${PROJECT_SOURCE_DIR}/tools/netns-run)
set(DBHG_FIXTURES_DIR ${CMAKE_CURRENT_SOURCE_DIR}/fixtures)

add_library(dbhg_catch_main STATIC catch_main.cc)
target_link_libraries(dbhg_catch_main PUBLIC Catch2::Catch2)
target_compile_features(dbhg_catch_main PUBLIC cxx_std_17)

# Hierarchies the sequencer's planner builds from the shipped libraries and plans, as the
# controller receives them (test/common/planned_hierarchy.h): for tests and benchmarks only.
add_library(dbhg_test_planned STATIC common/planned_hierarchy.cc)
target_link_libraries(dbhg_test_planned PUBLIC dbhg::sequencer dbhg::hierarchy_codec)
target_compile_definitions(dbhg_test_planned PRIVATE
  DBHG_BEHAVIORS_DIR="${PROJECT_SOURCE_DIR}/behaviors"
  DBHG_PLANS_DIR="${PROJECT_SOURCE_DIR}/tools/plans")
dbhg_target_warnings(dbhg_test_planned)

add_subdirectory(common)
add_subdirectory(lcmtypes)
add_subdirectory(core)
add_subdirectory(behaviors)
add_subdirectory(sequencer)
add_subdirectory(sim)
add_subdirectory(integration)
add_subdirectory(deliberator)
add_subdirectory(spy_plugins)
add_subdirectory(wire)
add_subdirectory(fuzz)
add_subdirectory(faults)
add_subdirectory(flood)
add_subdirectory(tools)
add_subdirectory(link)

# The benchmarks are run by tools/bench from its Release build, never under a sanitizer: the
# sanitizer builds leave them out of `all` (they still build on request, by name). Wherever they
# build they keep the build type's optimization (not the test sources' -O0), and so do the
# zero-allocation proofs (label alloc): they prove the real-time path as it is built, and at -O0
# their frames, with every message and hierarchy on the stack, outgrew its 8 MiB.
get_property(test_dirs DIRECTORY PROPERTY SUBDIRECTORIES)
foreach(dir IN LISTS test_dirs)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  set(benchmarks ${targets})
  list(FILTER benchmarks INCLUDE REGEX "^bench_")
  set(optimized ${targets})
  list(FILTER optimized INCLUDE REGEX "^bench_|_alloc(_tests)?$")
  foreach(target IN LISTS optimized)
    if(DBHG_TEST_O0)
      get_target_property(options ${target} COMPILE_OPTIONS)
      list(REMOVE_ITEM options -O0)
      set_target_properties(${target} PROPERTIES COMPILE_OPTIONS "${options}")
    endif()
  endforeach()
  if(benchmarks AND (DBHG_SANITIZE OR DBHG_TSAN))
    set_target_properties(${benchmarks} PROPERTIES EXCLUDE_FROM_ALL TRUE)
  endif()
endforeach()
