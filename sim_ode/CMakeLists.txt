# ODE simulator of the P2AT: physics, sensors, gripper, battery, faults (dbhg::sim, no bus and no
# clock), the p2at_sim process that adapts it to LCM, the bench_sim benchmark and the log tool.
# The wire protocols of the real robot (P2OS, SICK LMS200) and serial lines: no ODE, no bus; the
# simulator's serial devices and tools/bridge (p2at_bridge) share them.
add_library(dbhg_wire STATIC
  wire/lms200.cc
  wire/p2os.cc
  wire/serial_port.cc)
add_library(dbhg::wire ALIAS dbhg_wire)
target_include_directories(dbhg_wire PUBLIC ${PROJECT_SOURCE_DIR})
dbhg_target_warnings(dbhg_wire)

add_library(dbhg_sim STATIC
  battery.cc
  gripper.cc
  physics.cc
  sensor_faults.cc
  simulator.cc
  wire_devices.cc
  world.cc)
add_library(dbhg::sim ALIAS dbhg_sim)
target_include_directories(dbhg_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dbhg_sim PUBLIC dbhg::lcmtypes dbhg::wire dbhg::geometry PkgConfig::ODE Eigen3::Eigen
  PRIVATE dbhg::yaml)
dbhg_target_warnings(dbhg_sim)

add_executable(p2at_sim p2at_sim_main.cc serial_pty_mode.cc)
target_link_libraries(p2at_sim PRIVATE dbhg::sim dbhg::bus dbhg::cli)
dbhg_target_warnings(p2at_sim)

# A scripted lockstep commander for tests, benchmarks and pictures.
add_executable(p2at_drive p2at_drive_main.cc)
target_link_libraries(p2at_drive PRIVATE dbhg::sim dbhg::bus dbhg::cli)
dbhg_target_warnings(p2at_drive)

# Log to plot data: world geometry and trajectories as JSON for tools/plot_run.py.
add_executable(sim_log_extract sim_log_extract_main.cc)
target_link_libraries(sim_log_extract PRIVATE dbhg::sim dbhg::cli dbhg::json)
dbhg_target_warnings(sim_log_extract)
