# Perception: what the controller makes of its sensors, the derived data `pose-estimate` and
# `map` (docs/LIBRARY.md): the laser odometry, the scan-to-map localization, the sonar walls'
# heading, the sightings in the visit grid and the frontier search. std and Eigen only (no LCM):
# the controller feeds it core::State data, in the tick's perception phase.
add_library(dbhg_perception STATIC
  frontier.cc
  laser_odometry.cc
  scan_map.cc
  sightings.cc
  wall_heading.cc)
add_library(dbhg::perception ALIAS dbhg_perception)
target_link_libraries(dbhg_perception PUBLIC dbhg::core)
dbhg_target_warnings(dbhg_perception)
