# DBHG sequencer: behavior library, planner, arbitration, validation (and the executive).
# Depends on core's vocabulary (header-only), yaml-cpp and LCM; never on behaviors/: the
# sequencer knows behaviors only by their library descriptions (DESIGN.md section 1).
add_library(dbhg_sequencer_lib STATIC
  arbitration.cc
  json_writer.cc
  library_loader.cc
  planner.cc
  validation.cc)
add_library(dbhg::sequencer ALIAS dbhg_sequencer_lib)
target_include_directories(dbhg_sequencer_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dbhg_sequencer_lib PUBLIC dbhg::core dbhg::objectives yaml-cpp)
target_link_libraries(dbhg_sequencer_lib PRIVATE dbhg::json)
dbhg_target_warnings(dbhg_sequencer_lib)

add_executable(dbhg_plan apps/dbhg_plan.cc)
target_link_libraries(dbhg_plan PRIVATE dbhg::sequencer dbhg::cli dbhg::json)
dbhg_target_warnings(dbhg_plan)

# The executive side: Resource Manager, Behavior Executive, LCM conversions, --script runner,
# and the live process dbhg_sequencer.
target_sources(dbhg_sequencer_lib PRIVATE
  executive.cc
  hierarchy_msg.cc
  status_fit.cc
  resource_manager.cc
  robot_clock.cc
  script.cc)
target_link_libraries(dbhg_sequencer_lib PUBLIC dbhg::bus dbhg::hierarchy_codec)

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
