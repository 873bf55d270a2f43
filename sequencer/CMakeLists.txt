# DBHG sequencer, in two libraries (DESIGN.md section 1). Both depend on core's vocabulary and
# arbiters, never on behaviors/: the sequencer knows behaviors only by their library
# descriptions.
#  - dbhg::planner: behavior library, planner, arbitration, validation, their JSON. No bus, no
#    LCM: the offline planner dbhg_plan links only this.
#  - dbhg::sequencer: the executive side on top of it: Resource Manager, Behavior Executive, the
#    LCM conversions, the --script runner; the live process dbhg_sequencer.
add_library(dbhg_planner_lib STATIC
  arbitration.cc
  json_writer.cc
  library_loader.cc
  plan_output.cc
  planner.cc
  validation.cc)
add_library(dbhg::planner ALIAS dbhg_planner_lib)
target_include_directories(dbhg_planner_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dbhg_planner_lib PUBLIC dbhg::core dbhg::objectives yaml-cpp)
target_link_libraries(dbhg_planner_lib PRIVATE dbhg::json)
dbhg_target_warnings(dbhg_planner_lib)

add_executable(dbhg_plan apps/dbhg_plan.cc)
target_link_libraries(dbhg_plan PRIVATE dbhg::planner dbhg::cli dbhg::json)
dbhg_target_warnings(dbhg_plan)

add_library(dbhg_sequencer_lib STATIC
  executive.cc
  hierarchy_msg.cc
  status_fit.cc
  resource_manager.cc
  robot_clock.cc
  script.cc
  script_loader.cc)
add_library(dbhg::sequencer ALIAS dbhg_sequencer_lib)
target_link_libraries(dbhg_sequencer_lib PUBLIC dbhg::planner dbhg::bus dbhg::hierarchy_codec)
target_link_libraries(dbhg_sequencer_lib PRIVATE dbhg::json)
dbhg_target_warnings(dbhg_sequencer_lib)

add_executable(dbhg_sequencer apps/dbhg_sequencer.cc apps/sequencer_node.cc apps/journal.cc)
target_link_libraries(dbhg_sequencer PRIVATE dbhg::sequencer dbhg::bus dbhg::cli)
dbhg_target_warnings(dbhg_sequencer)

# Guard, run when this directory is done (so it also sees targets added further down): nothing
# in sequencer/ may link the concrete behaviors.
function(dbhg_sequencer_forbid_behaviors)
  get_property(targets DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t IN LISTS targets)
    get_target_property(libs ${t} LINK_LIBRARIES)
    get_target_property(ilibs ${t} INTERFACE_LINK_LIBRARIES)
    if("${libs};${ilibs}" MATCHES "dbhg_behaviors|dbhg::behaviors")
      message(FATAL_ERROR "${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt: target ${t} links "
                          "behaviors/; the sequencer knows behaviors only through the library "
                          "file (DESIGN.md sections 1 and 3)")
    endif()
  endforeach()
endfunction()
cmake_language(DEFER CALL dbhg_sequencer_forbid_behaviors)
