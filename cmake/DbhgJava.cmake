# dbhg_add_jar(TARGET name JAR path CLASSPATH cp SOURCES src... [JAVAC_FLAGS flag...]
#              [DEPENDS dep...])
# Compiles the listed sources (no GLOB) into a fresh class folder and jars them, as an explicit
# output built by the target `name` (part of ALL).
function(dbhg_add_jar)
  cmake_parse_arguments(PARSE_ARGV 0 arg "" "TARGET;JAR;CLASSPATH" "SOURCES;JAVAC_FLAGS;DEPENDS")
  set(classes ${CMAKE_CURRENT_BINARY_DIR}/${arg_TARGET}_classes)
  add_custom_command(
    OUTPUT ${arg_JAR}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${classes}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${classes}
    COMMAND ${Java_JAVAC_EXECUTABLE} ${arg_JAVAC_FLAGS} -cp ${arg_CLASSPATH} -d ${classes}
            ${arg_SOURCES}
    COMMAND ${Java_JAR_EXECUTABLE} cf ${arg_JAR} -C ${classes} .
    DEPENDS ${arg_SOURCES} ${arg_DEPENDS}
    COMMENT "javac + jar: ${arg_JAR}"
    VERBATIM)
  add_custom_target(${arg_TARGET} ALL DEPENDS ${arg_JAR})
endfunction()
