# The bus flood, small (docs/RELIABILITY.md "Flood"): 10^4 mutated messages across every channel
# against the running stack in real time. Asserts that no process crashed or logged a sanitizer
# report, that every process was still running and publishing after the flood, and that the reject
# counters account for what was sent; nothing about timing. Under `.ci/run` it runs in build-asan,
# against the ASan+UBSan binaries.
add_test(NAME flood.quick
  COMMAND ${PROJECT_SOURCE_DIR}/tools/fuzz-bus --no-build --no-baseline --no-mission
          --count 10000 --rate 2000 --build-dir ${CMAKE_BINARY_DIR}
          --out ${CMAKE_CURRENT_BINARY_DIR}/run --summary ${CMAKE_CURRENT_BINARY_DIR}/run/summary.json)
set_tests_properties(flood.quick PROPERTIES LABELS "flood;netns;quick" TIMEOUT 300)

# The account's arithmetic (tools/fuzz-bus): shortfalls only as large as the kernel's drops.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME flood.account COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_account.py)
set_tests_properties(flood.account PROPERTIES LABELS "flood;quick")
