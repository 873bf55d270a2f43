# The lcm-spy plugins (tools/spy_plugins/): JUnit 4 tests of their models and panels (headless,
# LCM on memq://), and the person-level check spy_plugins.live_stack: the stack in real time in
# the namespace, lcm-spy under Xvfb with the plugins, screenshot to PNG (labels gui;netns, so
# sanitizer runs can leave it out with -LE gui). docs/SPY_PLUGINS.md.
find_file(JUNIT4_JAR junit4.jar PATHS /usr/share/java NO_DEFAULT_PATH REQUIRED)
find_file(HAMCREST_JAR hamcrest.jar PATHS /usr/share/java NO_DEFAULT_PATH REQUIRED)

set(plugin_cp ${LCM_JAR}:${JCHART2D_JAR}:${DBHG_TYPES_JAR}:${DBHG_SPY_PLUGINS_JAR})
set(junit_classes HierarchyModelTest HierarchyTrackerTest QueueModelTest PanelRenderTest PluginTest)
set(test_sources ${CMAKE_CURRENT_SOURCE_DIR}/java/dbhg/spy/Messages.java)
foreach(name IN LISTS junit_classes)
  list(APPEND test_sources ${CMAKE_CURRENT_SOURCE_DIR}/java/dbhg/spy/${name}.java)
endforeach()
set(live_sources
  ${CMAKE_CURRENT_SOURCE_DIR}/live/dbhg/spy/LiveSpyCheck.java
  ${CMAKE_CURRENT_SOURCE_DIR}/live/lcm/spy/SpyAccess.java)

# One jar of JUnit tests, one of the live check (kept apart: lcm-spy's class scan loads every
# class on its classpath, and the live check's classpath has no JUnit).
set(tests_jar ${CMAKE_CURRENT_BINARY_DIR}/dbhg_spy_tests.jar)
set(live_jar ${CMAKE_CURRENT_BINARY_DIR}/dbhg_spy_live.jar)
set(jar_deps ${DBHG_SPY_PLUGINS_JAR} dbhg_spy_plugins_jar)
dbhg_add_jar(TARGET dbhg_spy_tests_jar JAR ${tests_jar}
  CLASSPATH ${plugin_cp}:${JUNIT4_JAR}:${HAMCREST_JAR} SOURCES ${test_sources}
  JAVAC_FLAGS -Xlint:all -Werror DEPENDS ${jar_deps})
dbhg_add_jar(TARGET dbhg_spy_live_jar JAR ${live_jar} CLASSPATH ${plugin_cp}
  SOURCES ${live_sources} JAVAC_FLAGS -Xlint:all -Werror DEPENDS ${jar_deps})

foreach(name IN LISTS junit_classes)
  add_test(NAME spy_plugins.${name}
    COMMAND ${Java_JAVA_EXECUTABLE} -Djava.awt.headless=true -Ddbhg.lcm.url=memq://
            -cp ${plugin_cp}:${tests_jar}:${JUNIT4_JAR}:${HAMCREST_JAR}
            org.junit.runner.JUnitCore dbhg.spy.${name})
  set_tests_properties(spy_plugins.${name} PROPERTIES LABELS "spy_plugins;java" TIMEOUT 60)
endforeach()

add_test(NAME spy_plugins.live_stack
  COMMAND ${DBHG_NETNS_RUN} ${CMAKE_CURRENT_SOURCE_DIR}/spy_live_test.sh ${plugin_cp}:${live_jar}
          ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/live)
set_tests_properties(spy_plugins.live_stack PROPERTIES
  LABELS "spy_plugins;java;gui;netns;integration" TIMEOUT 300)
