find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per module keeps failures easy to place and builds parallel.
function(ballplate_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ballplate_core GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE BALLPLATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30)
endfunction()

ballplate_test(kinematics_tests
  kinematics/exact_ik_test.cpp
  kinematics/thesis_ik_test.cpp
  kinematics/reachable_tilt_test.cpp
  kinematics/servo_map_test.cpp
)
ballplate_test(config_tests
  config/rig_config_test.cpp
)
ballplate_test(control_tests
  control/pid_axis_test.cpp
  control/ball_controller_test.cpp
  control/ball_estimator_test.cpp
  control/trajectory_test.cpp
)
