# The experiment runner's statistics and frozen configuration (tools/lib/experiment_*.py).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME tools.experiment_stats
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_experiment_stats.py)
