# lcm-spy plugins (Java, lcm.spy.SpyPlugin): the running hierarchy for ubf_status_t (with the
# UBF_HIERARCHY it names) and the dispatch queue for dbhg_status_t. tools/lcm-spy puts the jar on
# lcm-spy's classpath, where lcm-spy's class scan finds the plugins. docs/SPY_PLUGINS.md.
set(spy_sources)
foreach(name IN ITEMS Vocabulary HierarchyModel HierarchyCache HierarchyTracker QueueModel
                      ModelPanel HierarchyPanel QueuePanel BusTap ViewWindow HierarchyView
                      QueueView ViewPlugin UbfHierarchyPlugin DbhgQueuePlugin)
  list(APPEND spy_sources ${CMAKE_CURRENT_SOURCE_DIR}/src/dbhg/spy/${name}.java)
endforeach()
set(DBHG_SPY_PLUGINS_JAR ${CMAKE_CURRENT_BINARY_DIR}/dbhg_spy_plugins.jar)
set(DBHG_SPY_PLUGINS_JAR ${DBHG_SPY_PLUGINS_JAR} CACHE INTERNAL "The lcm-spy plugins jar")
dbhg_add_jar(TARGET dbhg_spy_plugins_jar JAR ${DBHG_SPY_PLUGINS_JAR}
  CLASSPATH ${LCM_JAR}:${DBHG_TYPES_JAR} SOURCES ${spy_sources} JAVAC_FLAGS -Xlint:all -Werror
  DEPENDS ${DBHG_TYPES_JAR} dbhg_lcmtypes_jar)
