# ubf_controller: the LCM adapter as a library (tests and benchmarks drive it without a
# process) and the app around it.
add_library(dbhg_controller STATIC
  controller.cc
  controller_node.cc
  convert.cc
  pose_state.cc
  replay.cc)
add_library(dbhg::controller ALIAS dbhg_controller)
target_link_libraries(dbhg_controller PUBLIC
  dbhg::core dbhg::perception dbhg::bus dbhg::hierarchy_codec)
# phase_json.h (header-only): the phase profile as JSON for the process and the benchmarks.
target_link_libraries(dbhg_controller PUBLIC dbhg::json)
dbhg_target_warnings(dbhg_controller)

add_executable(ubf_controller main.cc)
target_link_libraries(ubf_controller PRIVATE dbhg::controller dbhg::behaviors dbhg::cli)
dbhg_target_warnings(ubf_controller)
