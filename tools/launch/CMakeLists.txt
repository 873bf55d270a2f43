# tools/launch: the one start order of the stack and its launcher (docs/ARCHITECTURE.md,
# "Starting a multi-process run"). dbhg_launch_lib (stack.h) is what dbhg_launch and the
# integration tests (test/integration/stack.h, bench_stack) start the stack with.
add_library(dbhg_launch_lib STATIC stack.cc)
target_include_directories(dbhg_launch_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dbhg_launch_lib PUBLIC dbhg::process dbhg::bus PRIVATE yaml-cpp)
target_compile_definitions(dbhg_launch_lib PRIVATE
  DBHG_EXE_SIM="$<TARGET_FILE:p2at_sim>"
  DBHG_EXE_CONTROLLER="$<TARGET_FILE:ubf_controller>"
  DBHG_EXE_SEQUENCER="$<TARGET_FILE:dbhg_sequencer>"
  DBHG_EXE_DELIBERATOR="$<TARGET_FILE:dbhg_deliberator>"
  DBHG_EXE_RECORDER="$<TARGET_FILE:dbhg_recorder>"
  DBHG_EXE_BRIDGE="$<TARGET_FILE:p2at_bridge>"
  DBHG_CONFIGURED_BUILD_DIR="${PROJECT_BINARY_DIR}")
dbhg_target_warnings(dbhg_launch_lib)

add_executable(dbhg_launch launch_main.cc)
target_link_libraries(dbhg_launch PRIVATE dbhg_launch_lib dbhg::cli dbhg::json)
target_compile_definitions(dbhg_launch PRIVATE
  DBHG_NETNS_RUN="${PROJECT_SOURCE_DIR}/tools/netns-run"
  DBHG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
dbhg_target_warnings(dbhg_launch)
# A launch starts these: building the launcher builds the stack.
add_dependencies(dbhg_launch p2at_sim ubf_controller dbhg_sequencer dbhg_deliberator dbhg_recorder
                 p2at_bridge)
