# lcm-spy plugins (Java, lcm.spy.SpyPlugin): the running hierarchy for ubf_status_t (with the
# UBF_HIERARCHY it names) and the dispatch queue for dbhg_status_t. tools/lcm-spy puts the jar on
# lcm-spy's classpath, where lcm-spy's class scan finds the plugins. docs/SPY_PLUGINS.md.
set(spy_dir ${CMAKE_CURRENT_SOURCE_DIR}/src/dbhg/spy)
set(spy_sources)
foreach(name IN ITEMS Vocabulary HierarchyModel HierarchyCache HierarchyTracker QueueModel
                      ModelPanel HierarchyPanel QueuePanel BusTap ViewWindow HierarchyView
                      QueueView UbfHierarchyPlugin DbhgQueuePlugin)
  list(APPEND spy_sources ${spy_dir}/${name}.java)
endforeach()
set(spy_classes ${CMAKE_CURRENT_BINARY_DIR}/classes)
set(DBHG_SPY_PLUGINS_JAR ${CMAKE_CURRENT_BINARY_DIR}/dbhg_spy_plugins.jar)
set(DBHG_SPY_PLUGINS_JAR ${DBHG_SPY_PLUGINS_JAR} CACHE INTERNAL "The lcm-spy plugins jar")
add_custom_command(
  OUTPUT ${DBHG_SPY_PLUGINS_JAR}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${spy_classes}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${spy_classes}
  COMMAND ${Java_JAVAC_EXECUTABLE} -Xlint:all -Werror -cp ${LCM_JAR}:${DBHG_TYPES_JAR}
          -d ${spy_classes} ${spy_sources}
  COMMAND ${Java_JAR_EXECUTABLE} cf ${DBHG_SPY_PLUGINS_JAR} -C ${spy_classes} .
  DEPENDS ${spy_sources} ${DBHG_TYPES_JAR} dbhg_lcmtypes_jar
  COMMENT "javac + jar: ${DBHG_SPY_PLUGINS_JAR}"
  VERBATIM)
add_custom_target(dbhg_spy_plugins_jar ALL DEPENDS ${DBHG_SPY_PLUGINS_JAR})
