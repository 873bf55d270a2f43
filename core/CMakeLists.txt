# UBF runtime: std and Eigen only (no LCM, YAML or ODE). core/controller/ is the ubf_controller
# process and the only part of core that sees LCM.
add_library(dbhg_core STATIC
  arbiters/arbiters.cc
  hierarchy.cc
  hierarchy_description.cc
  node.cc
  reject.cc)
add_library(dbhg::core ALIAS dbhg_core)
target_include_directories(dbhg_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dbhg_core PUBLIC dbhg::geometry Eigen3::Eigen)
dbhg_target_warnings(dbhg_core)

add_subdirectory(perception)
add_subdirectory(controller)
