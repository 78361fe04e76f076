# The protocol code the firmware runs, compiled for the host from the very same files.
set(BALLPLATE_FIRMWARE_DIR ${PROJECT_SOURCE_DIR}/firmware/ballplate_firmware)
add_library(bp_protocol STATIC ${BALLPLATE_FIRMWARE_DIR}/bp_protocol.c)
target_include_directories(bp_protocol PUBLIC ${BALLPLATE_FIRMWARE_DIR})

# The core library: no Qt Widgets, shared by the app, the tests and the benchmarks.
add_library(ballplate_core STATIC
  config/json_fields.cpp
  config/rig_config.cpp
  config/data_paths.cpp
  kinematics/geometry.cpp
  kinematics/plate_pose.cpp
  kinematics/inverse_kinematics.cpp
  kinematics/forward_kinematics.cpp
  kinematics/servo_map.cpp
  kinematics/reachable_tilt.cpp
  actuation/pca9685_timing.cpp
  actuation/pulse_planner.cpp
  control/pid_gains.cpp
  control/pid_axis.cpp
  control/ball_controller.cpp
  control/ball_estimator.cpp
  control/trajectory.cpp
  twin/twin_params.cpp
  twin/ball_physics.cpp
  twin/servo_model.cpp
  twin/digital_twin.cpp
  twin/camera_model.cpp
  twin/scenario.cpp
  twin/closed_loop.cpp
  twin/metrics.cpp
  link/serial_port.cpp
  link/firmware_link.cpp
  rig/twin_rig.cpp
  vision/camera_calibration.cpp
  vision/file_helpers.cpp
  vision/plate_board.cpp
  vision/plate_detector.cpp
  vision/plate_tracker.cpp
  vision/level_reference.cpp
  vision/top_view.cpp
  vision/frame_source.cpp
  vision/ball_detector.cpp
  vision/calibration_session.cpp
  twin/camera_renderer.cpp
  twin/rendered_eye.cpp
  rig/serial_rig.cpp
  pipeline/loop_settings.cpp
  pipeline/twin_feed.cpp
  pipeline/capture_feed.cpp
  pipeline/control_loop.cpp
  pipeline/loop_service.cpp
  pipeline/twin_setup.cpp
  pipeline/profile.cpp
  pipeline/telemetry_recorder.cpp
)
target_include_directories(ballplate_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
find_package(Boost 1.74 REQUIRED COMPONENTS system)
find_package(OpenCV 4.5 REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d aruco)
find_package(Threads REQUIRED)
target_link_libraries(ballplate_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json bp_protocol
  Boost::system Threads::Threads ${OpenCV_LIBS})
target_compile_definitions(ballplate_core PRIVATE BALLPLATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The operator's program: command line now, the Qt GUI joins it later.
add_executable(ballplate
  app/main.cpp
  app/cli_args.cpp
  app/command_common.cpp
  app/command_kinematics.cpp
  app/command_sim.cpp
  app/command_link.cpp
  app/command_board.cpp
  app/command_vision.cpp
  app/sim_report.cpp
  app/command_live.cpp
)
target_link_libraries(ballplate PRIVATE ballplate_core)
set_target_properties(ballplate PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
