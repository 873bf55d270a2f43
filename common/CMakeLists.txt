# Helpers every program shares, each its own small library so a layer takes only what it needs:
#   dbhg::cli   the command line on CLI11 (--help, --lcm-url, exit 2 on bad input)
#   dbhg::yaml  YAML reading on yaml-cpp with one error format (FILE:LINE:COLUMN: FIELD: message)
find_package(CLI11 2.1 REQUIRED)

add_library(dbhg_cli STATIC cli.cc)
add_library(dbhg::cli ALIAS dbhg_cli)
target_include_directories(dbhg_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dbhg_cli PUBLIC CLI11::CLI11)
dbhg_target_warnings(dbhg_cli)

#   dbhg::json  JSON text on nlohmann-json (escaping, deterministic key order)
find_package(nlohmann_json 3.10 REQUIRED)
add_library(dbhg_json INTERFACE)
add_library(dbhg::json ALIAS dbhg_json)
target_include_directories(dbhg_json INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(dbhg_json INTERFACE nlohmann_json::nlohmann_json)

#   dbhg::geometry  pi, angle wrapping, 2-D poses (header-only, std only)
add_library(dbhg_geometry INTERFACE)
add_library(dbhg::geometry ALIAS dbhg_geometry)
target_include_directories(dbhg_geometry INTERFACE ${PROJECT_SOURCE_DIR})

#   dbhg::yaml (yaml-cpp is found by the top-level CMakeLists.txt)
add_library(dbhg_yaml STATIC yaml_reader.cc)
add_library(dbhg::yaml ALIAS dbhg_yaml)
target_include_directories(dbhg_yaml PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dbhg_yaml PUBLIC yaml-cpp)
dbhg_target_warnings(dbhg_yaml)

#   dbhg::process  a child process of a multi-process run (spawn, log file, stop and reap;
#                  docs/ARCHITECTURE.md, "Starting a multi-process run"); std and POSIX only
add_library(dbhg_process STATIC process.cc)
add_library(dbhg::process ALIAS dbhg_process)
target_include_directories(dbhg_process PUBLIC ${PROJECT_SOURCE_DIR})
dbhg_target_warnings(dbhg_process)
