# Faults during a mission (docs/RELIABILITY.md): kill -9 and restart of the sequencer, the
# deliberator and the controller during a lockstep collection run, keyed on sim time.
add_test(NAME faults.kill_and_restart
  COMMAND ${DBHG_NETNS_RUN} ${CMAKE_CURRENT_SOURCE_DIR}/kill_test.sh ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR})
set_tests_properties(faults.kill_and_restart PROPERTIES LABELS "faults;netns" TIMEOUT 300)
