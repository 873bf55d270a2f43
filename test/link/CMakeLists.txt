# The two-host harness's link (tools/twohost-run, dbhg_linkemu): it keeps the order of datagrams
# sent further apart than its jitter, also after a stall of its own (docs/LINKS.md).
add_test(NAME link.linkemu_keeps_order
  COMMAND ${PROJECT_SOURCE_DIR}/tools/twohost-run --delay-ms 20 --jitter-ms 5
          --build-dir ${PROJECT_BINARY_DIR} -- ${CMAKE_CURRENT_SOURCE_DIR}/linkemu_order.py)
set_tests_properties(link.linkemu_keeps_order PROPERTIES LABELS "link;netns" TIMEOUT 60)
# Chunked delivery (lcmtypes/bus/chunks.h): 256-node hierarchies, 11 fragments whole, reach a
# real-time controller across the link at 10 % loss per fragment, 20 ms delay, 5 ms jitter.
add_test(NAME link.chunked_hierarchy_at_10_percent_loss
  COMMAND ${PROJECT_SOURCE_DIR}/tools/twohost-run --loss 0.1 --delay-ms 20 --jitter-ms 5 --seed 3
          --build-dir ${PROJECT_BINARY_DIR} --
          ${CMAKE_CURRENT_SOURCE_DIR}/chunked_dispatch.sh ${PROJECT_BINARY_DIR} 8
          ${CMAKE_CURRENT_BINARY_DIR}/chunked_dispatch chunked)
set_tests_properties(link.chunked_hierarchy_at_10_percent_loss PROPERTIES
  LABELS "link;netns;realtime" TIMEOUT 120)
