# tools/fuzz_bus: the bus flood's generator (tools/fuzz-bus, docs/RELIABILITY.md "Flood").
# dbhg/visit.hpp hands every field of every type to a mutator (gen_visit.py, from the .lcm files).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
file(GLOB flood_lcm_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lcmtypes/*.lcm)
set(flood_visit_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
add_custom_command(
  OUTPUT ${flood_visit_dir}/dbhg/visit.hpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${flood_visit_dir}/dbhg
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gen_visit.py
          ${flood_visit_dir}/dbhg/visit.hpp ${flood_lcm_files}
  DEPENDS ${flood_lcm_files} ${CMAKE_CURRENT_SOURCE_DIR}/gen_visit.py
          ${PROJECT_SOURCE_DIR}/lcmtypes/gen/lcm_fields.py
  COMMENT "gen_visit.py: dbhg/visit.hpp"
  VERBATIM)
add_custom_target(dbhg_flood_visit DEPENDS ${flood_visit_dir}/dbhg/visit.hpp)

add_executable(dbhg_fuzz_bus main.cc flood.cc)
add_dependencies(dbhg_fuzz_bus dbhg_flood_visit)
target_include_directories(dbhg_fuzz_bus PRIVATE ${PROJECT_SOURCE_DIR} ${flood_visit_dir})
target_link_libraries(dbhg_fuzz_bus PRIVATE dbhg::hierarchy_codec dbhg::bus dbhg::json)
dbhg_target_warnings(dbhg_fuzz_bus)
