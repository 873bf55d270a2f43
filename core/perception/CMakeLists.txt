# Perception: the laser odometry and the scan-to-map localization. std and Eigen only (no LCM):
# the controller feeds it core::State data.
add_library(dbhg_perception STATIC
  laser_odometry.cc
  scan_map.cc
  wall_heading.cc)
add_library(dbhg::perception ALIAS dbhg_perception)
target_link_libraries(dbhg_perception PUBLIC dbhg::core)
dbhg_target_warnings(dbhg_perception)
