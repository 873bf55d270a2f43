# The plan format the deliberator and the sequencer share (DESIGN.md section 11): the OP, task
# and parameter model, its YAML loading (with the YAML reading helper the sequencer's library
# and script loaders use too) and its DBHG_OP / DBHG_STATUS conversions; the power policy, OP
# command, item status and executive state once, checked against the LCM constants. Depends on
# core's vocabulary (header-only), yaml-cpp and the LCM types; never on the layers that use it.
add_library(dbhg_objectives STATIC
  objectives.cc
  plan_file.cc
  plan_msg.cc)
add_library(dbhg::objectives ALIAS dbhg_objectives)
target_include_directories(dbhg_objectives PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dbhg_objectives PUBLIC dbhg::lcmtypes_headers dbhg::yaml)
dbhg_target_warnings(dbhg_objectives)
