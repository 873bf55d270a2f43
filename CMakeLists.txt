cmake_minimum_required(VERSION 3.25)
project(dbhg VERSION 0.1.0 LANGUAGES C CXX)

# Dynamic Behavior Hierarchy Generation (Peterson, Duffy, Hooper 2011) for a Pioneer P2AT.
# One folder per layer, one target per folder, each with a dbhg:: alias:
#   lcmtypes/  dbhg::lcmtypes, dbhg::bus   LCM types, Java jar, real-time transport
#   common/    dbhg::cli, dbhg::json,      what every layer shares: the command line (CLI11),
#              dbhg::geometry, dbhg::yaml  JSON text (nlohmann-json), pi, angles and poses, YAML
#              dbhg::process               reading with one error format (yaml-cpp), child processes
#   objectives/ dbhg::objectives           the plan format: OP model, YAML loading, DBHG_OP/STATUS
#   core/      dbhg::core                  UBF runtime (no LCM, YAML or ODE)
#   core/controller/                       ubf_controller (the only part of core that sees LCM)
#   behaviors/ dbhg::behaviors             P2AT behaviors, predicates, registry, lib.yaml
#   sequencer/ dbhg::planner                DBHG: library, planner, arbitration (no LCM)
#              dbhg::sequencer              Resource Manager, Behavior Executive, LCM conversions
#   sim_ode/   dbhg::sim, dbhg::wire       ODE P2AT simulator, worlds, p2at_sim; wire protocols
#   tools/                                 deliberator, p2at_bridge, launch/ (dbhg_launch),
#                                          experiments, demo/test/bench
#   test/                                  Catch2 tests per layer, integration tests, benchmarks

option(DBHG_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DBHG_TSAN "Build with ThreadSanitizer" OFF)
option(DBHG_WERROR "Treat warnings as errors" OFF)
option(DBHG_BUILD_TESTS "Build the tests" ON)
option(DBHG_FUZZ "Build the libFuzzer binaries of test/fuzz (clang; see tools/fuzz)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(DbhgWarnings)
include(DbhgLayers)
include(DbhgJava)

if(DBHG_SANITIZE AND DBHG_TSAN)
  message(FATAL_ERROR "DBHG_SANITIZE and DBHG_TSAN cannot be combined")
endif()
if(DBHG_SANITIZE OR DBHG_TSAN OR DBHG_FUZZ)
  # The sanitizer builds exist to run the tests and the fuzzers. At -O1 -g1 (line tables and
  # function names, all a sanitizer report needs) they compile 2.6 to 2.9 times faster than at
  # RelWithDebInfo's -O2 -g (GCC 12, ASan+UBSan, timed on test_wire.cc, planner.cc and
  # test_integration.cc), which keeps .ci/run inside its 30 minutes on 2 cores.
  foreach(lang C CXX)
    set(CMAKE_${lang}_FLAGS_RELWITHDEBINFO "-O1 -g1 -DNDEBUG")
  endforeach()
endif()
if(DBHG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DBHG_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR DBHG_SANITIZE OR DBHG_TSAN)
    message(FATAL_ERROR "DBHG_FUZZ needs clang (CXX=clang++-14) and no other sanitizer option")
  endif()
  # Coverage for libFuzzer in every library; ASan and UBSan turn a bad access into a crash.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DBHG_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# LCM 1.3.1's generated C++ decodes a double through an int64_t* and a float through an int32_t*
# (lcm_coretypes.h, __double_decode_array): a strict-aliasing violation. At -O2, GCC may then keep
# a value-initialized message's zeros across decode(): dbhg_localize read every SIM_TRUTH's x_m
# as 0 after decoding into a `truth_t truth{}`. No target may rely on strict aliasing.
add_compile_options(-fno-strict-aliasing)

find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
find_package(Java 17 REQUIRED COMPONENTS Development)
find_package(Threads REQUIRED)
find_program(LCM_GEN lcm-gen REQUIRED)
set(LCM_JAR /usr/share/java/lcm.jar CACHE FILEPATH "LCM's Java library")
set(JCHART2D_JAR /usr/share/java/jchart2d.jar CACHE FILEPATH "jchart2d, needed by lcm-spy")

if(DBHG_BUILD_TESTS)
  find_package(Catch2 2.13 REQUIRED)
  include(CTest)
  include(Catch)
endif()

add_subdirectory(lcmtypes)
add_subdirectory(common)
add_subdirectory(objectives)
add_subdirectory(core)
add_subdirectory(behaviors)
add_subdirectory(sequencer)
add_subdirectory(sim_ode)
add_subdirectory(tools)
if(DBHG_BUILD_TESTS)
  add_subdirectory(test)
endif()

# The layer table (README): the sequencer knows behaviors only by their descriptions, and the
# runtime library core/ sees neither LCM, YAML, ODE nor the layers above it.
dbhg_forbid_link(dbhg_sequencer_lib dbhg_behaviors)
dbhg_forbid_link(dbhg_planner_lib dbhg_behaviors)
# The controller process runs hierarchies it receives and never plans (tests may plan with the
# sequencer to build what it receives: test/common/planned_hierarchy.h).
foreach(target ubf_controller dbhg_controller)
  dbhg_forbid_link(${target} dbhg_sequencer_lib dbhg_objectives dbhg_test_planned yaml-cpp)
endforeach()
# The plan format sits below both of its users (the sequencer and the deliberator).
dbhg_forbid_link(dbhg_objectives dbhg_behaviors dbhg_sequencer_lib dbhg_deliberator_lib dbhg_core
                 dbhg_controller dbhg_bus dbhg_sim PkgConfig::ODE)
foreach(app dbhg_plan dbhg_sequencer)
  dbhg_forbid_link(${app} dbhg_behaviors)
endforeach()
# Planning is offline-capable: the planner library and dbhg_plan see no bus and no LCM.
foreach(target dbhg_planner_lib dbhg_plan)
  dbhg_forbid_link(${target} dbhg_bus dbhg_lcmtypes PkgConfig::LCM dbhg_sequencer_lib)
endforeach()
dbhg_forbid_link(dbhg_core dbhg_lcmtypes dbhg_bus dbhg_behaviors dbhg_sim yaml-cpp PkgConfig::LCM PkgConfig::ODE)
dbhg_forbid_link(dbhg_perception dbhg_lcmtypes dbhg_bus dbhg_behaviors dbhg_sim yaml-cpp PkgConfig::LCM
                 PkgConfig::ODE)
dbhg_forbid_link(dbhg_behaviors dbhg_lcmtypes dbhg_bus dbhg_sim yaml-cpp PkgConfig::LCM PkgConfig::ODE)
dbhg_forbid_link(dbhg_sim dbhg_core dbhg_behaviors)
dbhg_forbid_link(dbhg_wire dbhg_lcmtypes dbhg_bus dbhg_sim PkgConfig::LCM PkgConfig::ODE)
