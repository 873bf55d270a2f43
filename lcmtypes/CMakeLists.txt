# LCM types for every channel (DESIGN.md section 2), generated for C++ and Java.
# The list is explicit (no GLOB): adding a type means adding its name here.
set(DBHG_LCM_TYPES
  header_t odometry_t sonar_t laser_t blob_t blobs_t gripper_t bumpers_t frame_t cmd_t
  device_t device_cmd_t power_t truth_t
  ubf_param_t ubf_gate_t ubf_node_t ubf_condition_t ubf_hierarchy_t ubf_status_t
  op_param_t op_task_t op_t dbhg_item_t dbhg_status_t ack_t ubf_chunk_t)
set(DBHG_LCM_TYPES ${DBHG_LCM_TYPES} PARENT_SCOPE)

set(cpp_dir ${CMAKE_CURRENT_BINARY_DIR}/cpp)
set(java_dir ${CMAKE_CURRENT_BINARY_DIR}/java)
set(lcm_files)
set(cpp_headers)
set(java_sources)
foreach(type IN LISTS DBHG_LCM_TYPES)
  list(APPEND lcm_files ${CMAKE_CURRENT_SOURCE_DIR}/${type}.lcm)
  list(APPEND cpp_headers ${cpp_dir}/dbhg/${type}.hpp)
  list(APPEND java_sources ${java_dir}/dbhg/${type}.java)
endforeach()

list(JOIN DBHG_LCM_TYPES "," type_commas)
add_custom_command(
  OUTPUT ${cpp_headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${cpp_dir}
  COMMAND ${LCM_GEN} --cpp --cpp-std=c++11 --cpp-hpath ${cpp_dir} ${lcm_files}
  # The decoders' string lengths are checked from below too (patch_decoders.cmake says why).
  COMMAND ${CMAKE_COMMAND} -DDIR=${cpp_dir}/dbhg -DTYPES=${type_commas}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/patch_decoders.cmake
  DEPENDS ${lcm_files} ${CMAKE_CURRENT_SOURCE_DIR}/patch_decoders.cmake
  COMMENT "lcm-gen: C++ headers for ${CMAKE_CURRENT_SOURCE_DIR}"
  VERBATIM)

add_custom_command(
  OUTPUT ${java_sources}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${java_dir}
  COMMAND ${LCM_GEN} --java --jpath ${java_dir} ${lcm_files}
  DEPENDS ${lcm_files}
  COMMENT "lcm-gen: Java sources"
  VERBATIM)

set(DBHG_TYPES_JAR ${CMAKE_CURRENT_BINARY_DIR}/dbhg_lcmtypes.jar)
set(DBHG_TYPES_JAR ${DBHG_TYPES_JAR} CACHE INTERNAL "The project's LCM types jar")
dbhg_add_jar(TARGET dbhg_lcmtypes_jar JAR ${DBHG_TYPES_JAR} CLASSPATH ${LCM_JAR}
  SOURCES ${java_sources} JAVAC_FLAGS -nowarn -source 8 -target 8)

# Every field of every type as (path, value): the replays name the first field that differs.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(fields_header ${cpp_dir}/dbhg/fields.hpp)
add_custom_command(
  OUTPUT ${fields_header}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${cpp_dir}/dbhg
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gen/lcm_fields.py ${fields_header} ${lcm_files}
  DEPENDS ${lcm_files} ${CMAKE_CURRENT_SOURCE_DIR}/gen/lcm_fields.py
  COMMENT "lcm_fields.py: dbhg/fields.hpp"
  VERBATIM)

add_custom_target(dbhg_lcmtypes_cpp DEPENDS ${cpp_headers} ${fields_header})

# The generated types alone: their encode and decode are inline (lcm/lcm_coretypes.h), so code
# that only converts messages (the plan format's OP conversions, objectives/plan_msg.cc) needs
# no LCM library, and the offline planner dbhg_plan links none.
add_library(dbhg_lcmtypes_headers INTERFACE)
add_library(dbhg::lcmtypes_headers ALIAS dbhg_lcmtypes_headers)
add_dependencies(dbhg_lcmtypes_headers dbhg_lcmtypes_cpp)
target_include_directories(dbhg_lcmtypes_headers SYSTEM INTERFACE ${cpp_dir})
target_compile_features(dbhg_lcmtypes_headers INTERFACE cxx_std_17)

# The types with LCM itself, for whatever talks on the bus.
add_library(dbhg_lcmtypes INTERFACE)
add_library(dbhg::lcmtypes ALIAS dbhg_lcmtypes)
target_link_libraries(dbhg_lcmtypes INTERFACE dbhg::lcmtypes_headers PkgConfig::LCM)

# Real-time transport: preallocated encode/publish, raw subscribe/decode, meaning checks of
# every field, the stamp rule, drop counters and rate-limited logs (docs/RELIABILITY.md), the
# lockstep participant, LCM logs and replay checks (docs/CONTRACTS.md), and the MAC trailer of
# authenticated channels (docs/SECURITY.md).
add_library(dbhg_bus STATIC bus/bus.cc bus/channels.cc bus/validate.cc bus/input_guard.cc
  bus/lockstep.cc bus/lcm_log.cc bus/replay.cc bus/auth.cc bus/ubf_status.cc bus/receive_filter.cc
  bus/direct_receive.cc)
add_library(dbhg::bus ALIAS dbhg_bus)
target_include_directories(dbhg_bus PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dbhg_bus PUBLIC dbhg::lcmtypes dbhg::geometry Threads::Threads
  PRIVATE PkgConfig::SODIUM)
dbhg_target_warnings(dbhg_bus)

# The UBF_HIERARCHY codec: core::HierarchyDescription to and from the wire, allocation free,
# and its chunked delivery on UBF_CHUNK (bus/chunks.h).
# Its own target because it needs core, which the simulator (a dbhg::bus user) may not link.
add_library(dbhg_hierarchy_codec STATIC bus/hierarchy_codec.cc bus/hierarchy_input.cc
  bus/chunks.cc)
add_library(dbhg::hierarchy_codec ALIAS dbhg_hierarchy_codec)
target_link_libraries(dbhg_hierarchy_codec PUBLIC dbhg::bus dbhg::core)
dbhg_target_warnings(dbhg_hierarchy_codec)
