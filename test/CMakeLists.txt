# One Catch2 executable per layer; multi-process tests run inside tools/netns-run.

# Under ASan+UBSan the test sources themselves compile at -O0 (the code under test keeps the
# sanitizer build's -O1): Catch2's macros make them the slowest sources to optimize. Measured on
# a clean clone's build-asan: the test sources' compile time 1,043 s -> 590 s (CPU, summed), the
# ASan suite's run time unchanged (469 of 469 in 160 s).
if(DBHG_SANITIZE)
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
# sanitizer builds leave them out of `all` (they still build on request, by name).
if(DBHG_SANITIZE OR DBHG_TSAN)
  get_property(test_dirs DIRECTORY PROPERTY SUBDIRECTORIES)
  foreach(dir IN LISTS test_dirs)
    get_property(benchmarks DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
    list(FILTER benchmarks INCLUDE REGEX "^bench_")
    if(benchmarks)
      set_target_properties(${benchmarks} PROPERTIES EXCLUDE_FROM_ALL TRUE)
    endif()
  endforeach()
endif()
