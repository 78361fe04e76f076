# The core library: no Qt Widgets, shared by the app, the tests and the benchmarks.
add_library(ballplate_core STATIC
  config/json_fields.cpp
  config/rig_config.cpp
  kinematics/geometry.cpp
  kinematics/plate_pose.cpp
  kinematics/inverse_kinematics.cpp
  kinematics/forward_kinematics.cpp
  kinematics/servo_map.cpp
  kinematics/reachable_tilt.cpp
)
target_include_directories(ballplate_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(ballplate_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
