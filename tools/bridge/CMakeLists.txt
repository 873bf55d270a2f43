# p2at_bridge: the real P2AT on the bus (P2OS and SICK LMS200 over serial lines; docs/ROBOT.md).
# The logic (dbhg_bridge) is a plain library the tests drive with bytes.
add_library(dbhg_bridge STATIC bridge.cc links.cc)
target_include_directories(dbhg_bridge PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dbhg_bridge PUBLIC dbhg::wire dbhg::lcmtypes dbhg::sim)
dbhg_target_warnings(dbhg_bridge)

add_executable(p2at_bridge main.cc)
target_link_libraries(p2at_bridge PRIVATE dbhg_bridge dbhg::bus dbhg::cli)
dbhg_target_warnings(p2at_bridge)
