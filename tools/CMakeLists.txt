# tools: see the README's table; targets are added as the layer is built.
add_subdirectory(recorder)
add_subdirectory(deliberator)
add_subdirectory(linkemu)
add_subdirectory(dispatch_probe)
add_subdirectory(spy_plugins)
add_subdirectory(bridge)
add_subdirectory(faults)
add_subdirectory(fuzz_bus)
