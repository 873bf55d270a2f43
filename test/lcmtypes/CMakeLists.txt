# lcmtypes/ and the bus transport: round trips for every type, zero-allocation publish and
# receive over UDP, lcm-spy and Java decoding of C++ traffic.
add_executable(lcmtypes_tests test_lcmtypes.cc test_hierarchy_codec.cc test_input_checks.cc
  test_auth.cc test_hierarchy_input.cc test_datagram_sizes.cc test_lockstep.cc test_chunks.cc)
target_link_libraries(lcmtypes_tests PRIVATE dbhg::hierarchy_codec dbhg::bus dbhg_catch_main)
target_include_directories(lcmtypes_tests PRIVATE ${PROJECT_SOURCE_DIR})
dbhg_target_warnings(lcmtypes_tests)
catch_discover_tests(lcmtypes_tests PROPERTIES LABELS "lcmtypes")

# The kernel-side receive filter over real udpm sockets (lcmtypes/bus/receive_filter.h).
add_executable(lcmtypes_filter_tests test_receive_filter.cc)
target_link_libraries(lcmtypes_filter_tests PRIVATE dbhg::bus dbhg_catch_main)
target_include_directories(lcmtypes_filter_tests PRIVATE ${PROJECT_SOURCE_DIR})
dbhg_target_warnings(lcmtypes_filter_tests)
add_test(NAME lcmtypes.receive_filter
  COMMAND ${DBHG_NETNS_RUN} $<TARGET_FILE:lcmtypes_filter_tests>)
set_tests_properties(lcmtypes.receive_filter PROPERTIES LABELS "lcmtypes;netns" TIMEOUT 60)

# The allocation counter replaces malloc: its own executable, left out of sanitizer runs.
add_executable(lcmtypes_alloc_tests test_bus_alloc.cc)
target_link_libraries(lcmtypes_alloc_tests PRIVATE dbhg::hierarchy_codec dbhg_catch_main)
target_include_directories(lcmtypes_alloc_tests PRIVATE ${PROJECT_SOURCE_DIR})
dbhg_target_warnings(lcmtypes_alloc_tests)
add_test(NAME lcmtypes.bus_zero_allocation COMMAND ${DBHG_NETNS_RUN} $<TARGET_FILE:lcmtypes_alloc_tests>)
set_tests_properties(lcmtypes.bus_zero_allocation PROPERTIES
  LABELS "lcmtypes;alloc;netns" ENVIRONMENT "G_SLICE=always-malloc" TIMEOUT 120)

add_executable(dbhg_publish_samples publish_samples.cc)
target_link_libraries(dbhg_publish_samples PRIVATE dbhg::hierarchy_codec)
target_include_directories(dbhg_publish_samples PRIVATE ${PROJECT_SOURCE_DIR})
dbhg_target_warnings(dbhg_publish_samples)

# Java checks, compiled against LCM's jar and the project's types jar.
set(check_jar ${CMAKE_CURRENT_BINARY_DIR}/dbhg_checks.jar)
dbhg_add_jar(TARGET dbhg_checks_jar JAR ${check_jar} CLASSPATH ${LCM_JAR}:${DBHG_TYPES_JAR}
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/java/lcm/spy/SpyProbe.java
          ${CMAKE_CURRENT_SOURCE_DIR}/java/dbhg/check/LogCheck.java
  JAVAC_FLAGS -nowarn DEPENDS ${DBHG_TYPES_JAR} dbhg_lcmtypes_jar)

list(JOIN DBHG_LCM_TYPES "," type_list)
list(LENGTH DBHG_LCM_TYPES type_count)
set(channel_count 17)
set(check_cp "${LCM_JAR}:${JCHART2D_JAR}:${DBHG_TYPES_JAR}:${check_jar}")
add_test(NAME lcmtypes.lcm_spy_decodes_every_channel
  COMMAND ${DBHG_NETNS_RUN} ${CMAKE_CURRENT_SOURCE_DIR}/spy_test.sh ${check_cp}
          $<TARGET_FILE:dbhg_publish_samples> ${type_list} ${channel_count})
add_test(NAME lcmtypes.java_decodes_cpp_log
  COMMAND ${DBHG_NETNS_RUN} ${CMAKE_CURRENT_SOURCE_DIR}/log_test.sh ${check_cp}
          $<TARGET_FILE:dbhg_publish_samples> ${type_list} ${channel_count})
# The same with the command channels authenticated: the trailer leaves the decoding unchanged.
add_test(NAME lcmtypes.lcm_spy_decodes_authenticated
  COMMAND ${DBHG_NETNS_RUN} ${CMAKE_CURRENT_SOURCE_DIR}/spy_test.sh ${check_cp}
          $<TARGET_FILE:dbhg_publish_samples> ${type_list} ${channel_count} --key)
add_test(NAME lcmtypes.java_decodes_authenticated_log
  COMMAND ${DBHG_NETNS_RUN} ${CMAKE_CURRENT_SOURCE_DIR}/log_test.sh ${check_cp}
          $<TARGET_FILE:dbhg_publish_samples> ${type_list} ${channel_count} --key)
# A fleet on one bus: lcm-spy decodes every channel of two robots (ROBOT/SHORT names).
add_test(NAME lcmtypes.lcm_spy_decodes_fleet
  COMMAND ${DBHG_NETNS_RUN} ${CMAKE_CURRENT_SOURCE_DIR}/spy_test.sh ${check_cp}
          $<TARGET_FILE:dbhg_publish_samples> ${type_list} ${channel_count} "" a,b)
set_tests_properties(lcmtypes.lcm_spy_decodes_every_channel lcmtypes.java_decodes_cpp_log
  lcmtypes.lcm_spy_decodes_authenticated lcmtypes.java_decodes_authenticated_log
  lcmtypes.lcm_spy_decodes_fleet PROPERTIES LABELS "lcmtypes;netns;java" TIMEOUT 120)

# tools/bench --only auth: the cost of signing and verifying (docs/SECURITY.md).
add_executable(bench_auth bench_auth.cc)
target_link_libraries(bench_auth PRIVATE dbhg::hierarchy_codec dbhg::bus dbhg::json)
target_include_directories(bench_auth PRIVATE ${PROJECT_SOURCE_DIR})
dbhg_target_warnings(bench_auth)

# The channel names of a robot (--robot): its own executable, since SetRobot is once a process.
add_executable(channels_tests test_channels.cc)
target_link_libraries(channels_tests PRIVATE dbhg::bus dbhg_catch_main)
target_include_directories(channels_tests PRIVATE ${PROJECT_SOURCE_DIR})
dbhg_target_warnings(channels_tests)
catch_discover_tests(channels_tests PROPERTIES LABELS "lcmtypes")
