# Coverage-guided fuzzing (docs/RELIABILITY.md). The targets are plain functions
# (dbhg_fuzz_targets); every build replays the seed corpora and the kept crash inputs under ctest
# (fuzz_replay, label fuzz); a DBHG_FUZZ build (clang, tools/fuzz) links one libFuzzer binary per
# target instead.
set(DBHG_FUZZ_TARGETS
  lcm_odometry_t lcm_sonar_t lcm_laser_t lcm_blobs_t lcm_gripper_t lcm_bumpers_t lcm_frame_t
  lcm_cmd_t lcm_device_cmd_t lcm_power_t lcm_truth_t lcm_ubf_hierarchy_t lcm_ubf_chunk_t
  lcm_ubf_status_t lcm_op_t lcm_dbhg_status_t
  library op_plan world script)

add_library(dbhg_fuzz_targets STATIC targets.cc targets_lcm.cc targets_files.cc)
target_include_directories(dbhg_fuzz_targets PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(dbhg_fuzz_targets PRIVATE DBHG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(dbhg_fuzz_targets PUBLIC dbhg::controller dbhg::behaviors dbhg::sequencer
                      dbhg::sim dbhg::deliberator dbhg::bus)
dbhg_target_warnings(dbhg_fuzz_targets)

# Seeds: the tests' samples and real traffic, generated (an LCM seed carries its type's
# fingerprint), and the shipped and test files of each loader, copied.
set(src ${PROJECT_SOURCE_DIR})
set(DBHG_FUZZ_SEED_FILES
  library=${src}/behaviors/lib.yaml
  library=${src}/behaviors/vfh.yaml
  library=${src}/test/fixtures/sequencer/paper_lib.yaml
  library=${src}/test/fixtures/sequencer/vfh.yaml
  op_plan=${src}/tools/plans/collect.yaml
  op_plan=${src}/tools/plans/hallway.yaml
  op_plan=${src}/test/fixtures/sequencer/table5.yaml
  op_plan=${src}/test/fixtures/sequencer/hallway_op.yaml
  op_plan=${src}/test/fixtures/integration/collect_one.yaml
  op_plan=${src}/test/behaviors/table5.yaml
  world=${src}/sim_ode/worlds/power.yaml
  world=${src}/sim_ode/worlds/hallway.yaml
  world=${src}/test/fixtures/integration/one_target.yaml)
set(scripts allstop_then_op controller_restart device_loss failure_recovery plan_ahead
            power_policy progress reject_resend stale)
set(script_dir ${src}/test/fixtures/sequencer/scripts)
list(APPEND DBHG_FUZZ_SEED_FILES library=${script_dir}/lib.yaml op_plan=${script_dir}/ops.yaml)
set(traffic_args)
foreach(s IN LISTS scripts)
  list(APPEND DBHG_FUZZ_SEED_FILES script=${script_dir}/${s}.yaml)
  list(APPEND traffic_args --traffic ${script_dir}/lib.yaml ${script_dir}/${s}.yaml)
endforeach()
set(seed_files)
foreach(spec IN LISTS DBHG_FUZZ_SEED_FILES)
  string(REGEX REPLACE "^[a-z_]+=" "" file "${spec}")
  list(APPEND seed_files ${file})
endforeach()

add_executable(fuzz_seeds seeds_main.cc)
target_link_libraries(fuzz_seeds PRIVATE dbhg_fuzz_targets)
dbhg_target_warnings(fuzz_seeds)
set(DBHG_FUZZ_SEED_DIR ${CMAKE_CURRENT_BINARY_DIR}/seeds)
set(seed_stamp ${CMAKE_CURRENT_BINARY_DIR}/seeds.stamp)
add_custom_command(
  OUTPUT ${seed_stamp}
  COMMAND fuzz_seeds ${DBHG_FUZZ_SEED_DIR} --world ${src}/sim_ode/worlds/power.yaml
          ${traffic_args} ${DBHG_FUZZ_SEED_FILES}
  COMMAND ${CMAKE_COMMAND} -E touch ${seed_stamp}
  DEPENDS fuzz_seeds ${seed_files}
  COMMENT "fuzz seed corpora: ${DBHG_FUZZ_SEED_DIR}"
  VERBATIM)
add_custom_target(dbhg_fuzz_seeds ALL DEPENDS ${seed_stamp})

set(regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
if(DBHG_FUZZ)
  set(fuzzers)
  foreach(t IN LISTS DBHG_FUZZ_TARGETS)
    add_executable(fuzz_${t} libfuzzer_main.cc)
    target_compile_definitions(fuzz_${t} PRIVATE DBHG_FUZZ_TARGET="${t}")
    target_link_libraries(fuzz_${t} PRIVATE dbhg_fuzz_targets)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    list(APPEND fuzzers fuzz_${t})
  endforeach()
  add_custom_target(dbhg_fuzzers DEPENDS ${fuzzers} dbhg_fuzz_seeds)
else()
  add_executable(fuzz_replay replay_main.cc)
  target_link_libraries(fuzz_replay PRIVATE dbhg_fuzz_targets)
  dbhg_target_warnings(fuzz_replay)
  foreach(t IN LISTS DBHG_FUZZ_TARGETS)
    set(inputs ${DBHG_FUZZ_SEED_DIR}/${t})
    if(EXISTS ${regressions}/${t})
      list(APPEND inputs ${regressions}/${t})
    endif()
    add_test(NAME fuzz.replay_${t} COMMAND fuzz_replay ${t} ${inputs})
    set_tests_properties(fuzz.replay_${t} PROPERTIES LABELS "fuzz" TIMEOUT 300)
  endforeach()
endif()
