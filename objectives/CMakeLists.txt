# Objectives plans as the deliberator and the sequencer share them: the power policy, the OP
# item status and the executive state, with their names, checked against the LCM constants.
add_library(dbhg_objectives STATIC objectives.cc)
add_library(dbhg::objectives ALIAS dbhg_objectives)
target_include_directories(dbhg_objectives PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dbhg_objectives PUBLIC dbhg::lcmtypes)
dbhg_target_warnings(dbhg_objectives)
