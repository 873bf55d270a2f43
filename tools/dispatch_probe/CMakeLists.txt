# dbhg_dispatch_probe: the dispatch latency of large hierarchies across a link (docs/LINKS.md,
# "Large hierarchies"), chunked against sent whole.
add_executable(dbhg_dispatch_probe dispatch_probe.cc)
dbhg_target_warnings(dbhg_dispatch_probe)
target_link_libraries(dbhg_dispatch_probe PRIVATE dbhg::cli dbhg::hierarchy_codec)
