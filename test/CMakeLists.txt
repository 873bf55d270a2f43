# One Catch2 executable per layer; multi-process tests run inside tools/netns-run.
set(DBHG_NETNS_RUN ${PROJECT_SOURCE_DIR}/tools/netns-run)
set(DBHG_FIXTURES_DIR ${CMAKE_CURRENT_SOURCE_DIR}/fixtures)

add_library(dbhg_catch_main STATIC catch_main.cc)
target_link_libraries(dbhg_catch_main PUBLIC Catch2::Catch2)
target_compile_features(dbhg_catch_main PUBLIC cxx_std_17)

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
