# Behavior library tests (label behaviors): every behavior on constructed sensor states, the
# predicates at their thresholds, and lib.yaml / vfh.yaml against the registry.
add_executable(test_behaviors
  test_avoid.cc
  test_explore.cc
  test_gripper.cc
  test_library.cc
  test_motion.cc
  new_counter.cc
  test_predicates.cc
  test_target.cc
  test_vfh.cc)
target_link_libraries(test_behaviors PRIVATE dbhg::behaviors dbhg_catch_main yaml-cpp)
target_compile_definitions(test_behaviors PRIVATE DBHG_BEHAVIORS_DIR="${PROJECT_SOURCE_DIR}/behaviors")
dbhg_target_warnings(test_behaviors)
catch_discover_tests(test_behaviors TEST_PREFIX "behaviors: " PROPERTIES LABELS behaviors)

# The behaviors in closed loop with the ODE simulator and the real controller::Controller (no
# bus, one process; test/behaviors/controller_loop.h): the paper's Deliver, hallway and Find/Get.
add_executable(test_behaviors_sim test_sim_loop.cc)
target_link_libraries(test_behaviors_sim PRIVATE dbhg::behaviors dbhg::controller dbhg::sim dbhg_catch_main)
target_compile_definitions(test_behaviors_sim PRIVATE DBHG_WORLDS_DIR="${PROJECT_SOURCE_DIR}/sim_ode/worlds")
dbhg_target_warnings(test_behaviors_sim)
catch_discover_tests(test_behaviors_sim TEST_PREFIX "behaviors sim: " PROPERTIES LABELS behaviors)

# The VFH add-on end to end: the sequencer's planner plans Deliver and the hallway with and
# without behaviors/vfh.yaml, and the planned hierarchies drive the ODE simulator.
add_executable(test_behaviors_sim_vfh test_sim_vfh.cc)
target_link_libraries(test_behaviors_sim_vfh PRIVATE dbhg::behaviors dbhg::controller dbhg_test_planned
                      dbhg::sim dbhg_catch_main)
target_compile_definitions(test_behaviors_sim_vfh PRIVATE
  DBHG_BEHAVIORS_DIR="${PROJECT_SOURCE_DIR}/behaviors"
  DBHG_WORLDS_DIR="${PROJECT_SOURCE_DIR}/sim_ode/worlds"
  DBHG_PLANS_DIR="${PROJECT_SOURCE_DIR}/tools/plans")
dbhg_target_warnings(test_behaviors_sim_vfh)
catch_discover_tests(test_behaviors_sim_vfh TEST_PREFIX "behaviors sim vfh: " PROPERTIES LABELS behaviors)

# The collection of one target as one OP (tools/plans/collect_one.yaml), planned and run closed
# loop on the power world.
add_executable(test_behaviors_sim_collect_one test_sim_collect_one.cc)
target_link_libraries(test_behaviors_sim_collect_one PRIVATE dbhg::behaviors dbhg::controller
                      dbhg_test_planned dbhg::sim dbhg_catch_main)
target_compile_definitions(test_behaviors_sim_collect_one PRIVATE
  DBHG_WORLDS_DIR="${PROJECT_SOURCE_DIR}/sim_ode/worlds")
dbhg_target_warnings(test_behaviors_sim_collect_one)
catch_discover_tests(test_behaviors_sim_collect_one TEST_PREFIX "behaviors sim one op: "
                     PROPERTIES LABELS behaviors)

# lib.yaml against the sequencer's planner, through dbhg_plan's command line (Table 6).
if(TARGET dbhg_plan)
  add_executable(test_behaviors_plan test_plan.cc)
  target_link_libraries(test_behaviors_plan PRIVATE dbhg_catch_main yaml-cpp)
  target_compile_definitions(test_behaviors_plan PRIVATE
    DBHG_PLAN="$<TARGET_FILE:dbhg_plan>"
    DBHG_BEHAVIORS_DIR="${PROJECT_SOURCE_DIR}/behaviors"
    DBHG_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  add_dependencies(test_behaviors_plan dbhg_plan)
  dbhg_target_warnings(test_behaviors_plan)
  catch_discover_tests(test_behaviors_plan TEST_PREFIX "behaviors plan: " PROPERTIES LABELS behaviors)
endif()
