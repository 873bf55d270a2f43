# The deliberator (DESIGN.md section 1): plan file, power strategies, the predictive strategy's
# MDP and the mission state machine in dbhg::deliberator (no bus); dbhg_deliberator adapts it to LCM.
add_library(dbhg_deliberator_lib STATIC
  plan.cc
  power_mdp.cc
  strategy.cc
  mission.cc
  progress.cc
  report.cc)
add_library(dbhg::deliberator ALIAS dbhg_deliberator_lib)
target_include_directories(dbhg_deliberator_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dbhg_deliberator_lib PUBLIC dbhg::objectives yaml-cpp)
target_link_libraries(dbhg_deliberator_lib PUBLIC dbhg::json)
dbhg_target_warnings(dbhg_deliberator_lib)

add_executable(dbhg_deliberator main.cc)
target_link_libraries(dbhg_deliberator PRIVATE dbhg::deliberator dbhg::bus dbhg::cli)
dbhg_target_warnings(dbhg_deliberator)
