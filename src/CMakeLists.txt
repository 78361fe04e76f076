# The protocol code the firmware runs, compiled for the host from the very same files.
set(BALLPLATE_FIRMWARE_DIR ${PROJECT_SOURCE_DIR}/firmware/ballplate_firmware)
add_library(bp_protocol STATIC ${BALLPLATE_FIRMWARE_DIR}/bp_protocol.c)
target_include_directories(bp_protocol PUBLIC ${BALLPLATE_FIRMWARE_DIR})

# The core library: no Qt Widgets, shared by the app, the tests and the benchmarks.
add_library(ballplate_core STATIC
  common/event_log.cpp
  common/reason_tally.cpp
  common/sha256.cpp
  common/version.cpp
  config/json_fields.cpp
  config/schema_upgrade.cpp
  config/rig_config.cpp
  config/data_paths.cpp
  config/session_log.cpp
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
  control/hold_watch.cpp
  control/lap_learner.cpp
  control/estimator_tuning.cpp
  control/trajectory.cpp
  control/move_planner.cpp
  control/move_plan.cpp
  control/setpoint_stream.cpp
  control/stream_follower.cpp
  control/sequence.cpp
  control/rounded_loop.cpp
  twin/twin_params.cpp
  twin/ball_physics.cpp
  twin/servo_model.cpp
  twin/digital_twin.cpp
  twin/camera_model.cpp
  twin/scenario.cpp
  twin/closed_loop.cpp
  twin/metrics.cpp
  twin/twin_population.cpp
  tuning/performance.cpp
  tuning/clicked_step.cpp
  tuning/second_order_design.cpp
  tuning/candidate_ranking.cpp
  tuning/design_search.cpp
  tuning/gain_search.cpp
  tuning/candidate_variants.cpp
  tuning/gain_tuner.cpp
  tuning/population_check.cpp
  link/serial_port.cpp
  link/firmware_link.cpp
  link/intel_hex.cpp
  link/firmware_flasher.cpp
  twin/twin_rig.cpp
  vision/camera_calibration.cpp
  vision/file_helpers.cpp
  vision/plate_board.cpp
  vision/corner_strength.cpp
  vision/tilt_doubt.cpp
  vision/saddle_refinement.cpp
  vision/plate_detector.cpp
  vision/board_diagnosis.cpp
  vision/plate_tracker.cpp
  vision/level_reference.cpp
  vision/top_view.cpp
  vision/frame_source.cpp
  vision/ball_detector.cpp
  vision/calibration_session.cpp
  vision/frame_tracker.cpp
  twin/camera_renderer.cpp
  twin/rendered_eye.cpp
  twin/scenario_camera.cpp
  rig/serial_rig.cpp
  safety/arming.cpp
  safety/supervisor.cpp
  safety/supervised_flash.cpp
  safety/rig_watch.cpp
  rig/firmware_settings.cpp
  pipeline/loop_settings.cpp
  pipeline/twin_feed.cpp
  pipeline/capture_feed.cpp
  pipeline/target_runner.cpp
  pipeline/level_capture.cpp
  pipeline/control_loop.cpp
  pipeline/loop_service.cpp
  pipeline/twin_setup.cpp
  pipeline/settings_json.cpp
  pipeline/gains_file.cpp
  pipeline/recording_info.cpp
  pipeline/profile.cpp
  pipeline/telemetry_recorder.cpp
  pipeline/telemetry_stream.cpp
  pipeline/setpoint_listener.cpp
  commission/plate_probe.cpp
  commission/two_sided.cpp
  commission/servo_check.cpp
  commission/level_trims.cpp
  commission/servo_map_fit.cpp
  commission/timing.cpp
  commission/ball_fit.cpp
  commission/commissioning.cpp
  commission/on_the_twin.cpp
)
target_include_directories(ballplate_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
find_package(Boost 1.74 REQUIRED COMPONENTS system)
find_package(OpenCV 4.5 REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d aruco)
find_package(Threads REQUIRED)
target_link_libraries(ballplate_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json bp_protocol
  Boost::system Threads::Threads ${OpenCV_LIBS})
# The firmware version this build ships, read from the sketch so the two cannot drift (and read
# again whenever the sketch's codes change).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${BALLPLATE_FIRMWARE_DIR}/bp_codes.h)
file(STRINGS ${BALLPLATE_FIRMWARE_DIR}/bp_codes.h BALLPLATE_FIRMWARE_VERSION_LINE
  REGEX "#define BP_FIRMWARE_VERSION ")
string(REGEX REPLACE ".*\"(.*)\".*" "\\1" BALLPLATE_FIRMWARE_VERSION "${BALLPLATE_FIRMWARE_VERSION_LINE}")
target_compile_definitions(ballplate_core PRIVATE BALLPLATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  BALLPLATE_FIRMWARE_VERSION="${BALLPLATE_FIRMWARE_VERSION}"
  BALLPLATE_VERSION_TEXT="${PROJECT_VERSION}"
  BALLPLATE_BUILD_DIR="${PROJECT_BINARY_DIR}")

# The operator's GUI: Qt Widgets panels over the core's loop. Forms live in ui/.
find_package(Qt5 5.15 REQUIRED COMPONENTS Widgets Charts)
add_library(ballplate_gui STATIC
  gui/image_view.cpp
  gui/image_convert.cpp
  gui/loop_host.cpp
  gui/source_panel.cpp
  gui/camera_panel.cpp
  gui/top_view_panel.cpp
  gui/detection_panel.cpp
  gui/manual_panel.cpp
  gui/control_panel.cpp
  gui/tuning_panel.cpp
  gui/plot_navigator.cpp
  gui/plots_panel.cpp
  gui/calibration_wizard.cpp
  gui/profile_actions.cpp
  gui/recording_control.cpp
  gui/tuner_offer.cpp
  gui/operator_habits.cpp
  gui/live_stop_dialogs.cpp
  gui/log_panel.cpp
  gui/mode_selector.cpp
  gui/main_window.cpp
  gui/main_window_keys.cpp
  gui/main_window_layout.cpp
  gui/main_window_menus.cpp
  gui/gui_main.cpp
  gui/flash_dialog.cpp
  gui/commission_dialog.cpp
  gui/user_files.hpp
  ${PROJECT_SOURCE_DIR}/ui/source_panel.ui
  ${PROJECT_SOURCE_DIR}/ui/camera_panel.ui
  ${PROJECT_SOURCE_DIR}/ui/top_view_panel.ui
  ${PROJECT_SOURCE_DIR}/ui/detection_panel.ui
  ${PROJECT_SOURCE_DIR}/ui/manual_panel.ui
  ${PROJECT_SOURCE_DIR}/ui/control_panel.ui
  ${PROJECT_SOURCE_DIR}/ui/tuning_panel.ui
  ${PROJECT_SOURCE_DIR}/ui/plots_panel.ui
  ${PROJECT_SOURCE_DIR}/ui/commission_dialog.ui
)
set_target_properties(ballplate_gui PROPERTIES AUTOMOC ON AUTOUIC ON
  AUTOUIC_SEARCH_PATHS ${PROJECT_SOURCE_DIR}/ui)
target_include_directories(ballplate_gui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/gui)
target_link_libraries(ballplate_gui PUBLIC ballplate_core Qt5::Widgets Qt5::Charts)

# The operator's program: the GUI, or with a command the command-line tools.
add_executable(ballplate
  app/main.cpp
  app/cli_args.cpp
  app/command_common.cpp
  app/command_kinematics.cpp
  app/command_sim.cpp
  app/command_tune.cpp
  app/command_commission.cpp
  app/command_link.cpp
  app/command_board.cpp
  app/command_vision.cpp
  app/sim_report.cpp
  app/command_live.cpp
  app/command_paths.cpp
  app/command_flash.cpp
)
target_link_libraries(ballplate PRIVATE ballplate_core ballplate_gui)
set_target_properties(ballplate PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
