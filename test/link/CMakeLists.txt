# The two-host harness's link (tools/twohost-run, dbhg_linkemu): it keeps the order of datagrams
# sent further apart than its jitter, also after a stall of its own (docs/LINKS.md).
add_test(NAME link.linkemu_keeps_order
  COMMAND ${PROJECT_SOURCE_DIR}/tools/twohost-run --delay-ms 20 --jitter-ms 5
          --build-dir ${PROJECT_BINARY_DIR} -- ${CMAKE_CURRENT_SOURCE_DIR}/linkemu_order.py)
set_tests_properties(link.linkemu_keeps_order PROPERTIES LABELS "link;netns" TIMEOUT 60)
