find_package(GTest REQUIRED)
include(GoogleTest)

# Tests never read or write the user's own files: their home (and so their XDG folders) is a
# scratch one.
set(BALLPLATE_TEST_HOME ${PROJECT_BINARY_DIR}/test-home)

# One test executable per module keeps failures easy to place and builds parallel.
function(ballplate_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ballplate_core GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE BALLPLATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30
    PROPERTIES ENVIRONMENT "HOME=${BALLPLATE_TEST_HOME}")
endfunction()

ballplate_test(kinematics_tests
  kinematics/exact_ik_test.cpp
  kinematics/thesis_ik_test.cpp
  kinematics/reachable_tilt_test.cpp
  kinematics/servo_map_test.cpp
)
ballplate_test(config_tests
  config/rig_config_test.cpp
  config/data_paths_test.cpp
  common/latest_mailbox_test.cpp
  common/median_test.cpp
  common/reason_tally_test.cpp
  common/event_log_test.cpp
  common/sha256_test.cpp
  config/schema_upgrade_test.cpp
)
ballplate_test(protocol_tests
  protocol/protocol_test.cpp
  protocol/intel_hex_test.cpp
  protocol/settings_table_test.cpp
)
if(BALLPLATE_FUZZ)
  # The parser itself carries the fuzzer's coverage instrumentation, not only the harness:
  # otherwise libFuzzer sees a handful of edges and mutates blind (tools/fuzz.sh runs these).
  add_library(bp_protocol_fuzzed STATIC ${PROJECT_SOURCE_DIR}/firmware/ballplate_firmware/bp_protocol.c)
  target_include_directories(bp_protocol_fuzzed PUBLIC ${PROJECT_SOURCE_DIR}/firmware/ballplate_firmware)
  target_compile_options(bp_protocol_fuzzed PRIVATE -fsanitize=fuzzer-no-link,address,undefined -O1 -g)
  foreach(harness protocol_fuzz sealed_line_fuzz)
    add_executable(${harness} protocol/${harness}.cpp)
    target_link_libraries(${harness} PRIVATE bp_protocol_fuzzed)
    target_compile_options(${harness} PRIVATE -fsanitize=fuzzer,address,undefined -O1 -g)
    target_link_options(${harness} PRIVATE -fsanitize=fuzzer,address,undefined)
  endforeach()
endif()
ballplate_test(vision_tests
  vision/camera_calibration_test.cpp
  vision/plate_board_test.cpp
  vision/plate_pose_test.cpp
  vision/ball_detection_test.cpp
  vision/calibration_session_test.cpp
  vision/plate_tracker_test.cpp
  vision/level_reference_test.cpp
  vision/top_view_and_sources_test.cpp
  vision/traced_scene.cpp
  vision/independent_frames_test.cpp
  vision/real_photographs_test.cpp
)
ballplate_test(control_tests
  control/pid_axis_test.cpp
  control/ball_controller_test.cpp
  control/ball_estimator_test.cpp
  control/hold_watch_test.cpp
  control/lap_learner_test.cpp
  control/trajectory_test.cpp
  control/move_planner_test.cpp
  control/move_plan_test.cpp
  control/stream_follower_test.cpp
  control/sequence_test.cpp
)
ballplate_test(twin_tests
  actuation/pulse_planner_test.cpp
  twin/ball_physics_test.cpp
  twin/servo_model_test.cpp
  twin/scenario_test.cpp
  twin/closed_loop_test.cpp
  twin/scenario_camera_test.cpp
  twin/rendered_eye_test.cpp
  twin/twin_population_test.cpp
  twin/setpoint_stream_test.cpp
  twin/metrics_test.cpp
)
ballplate_test(safety_tests
  safety/supervisor_test.cpp
)
ballplate_test(tuning_tests
  tuning/tuning_test.cpp
  tuning/clicked_step_test.cpp
)
ballplate_test(commission_tests
  commission/commission_test.cpp
)
ballplate_test(pipeline_tests
  pipeline/control_loop_test.cpp
  pipeline/target_runner_test.cpp
  pipeline/loop_service_test.cpp
  pipeline/profile_and_recorder_test.cpp
  pipeline/telemetry_stream_test.cpp
  pipeline/setpoint_listener_test.cpp
  pipeline/bad_files_test.cpp
)

# Sanitized builds run several times slower (tools/sanitize.sh): per-test time-outs scale.
set(BALLPLATE_TEST_TIMEOUT_SCALE 1 CACHE STRING "multiplies the per-test time-outs")
math(EXPR BALLPLATE_GUI_TIMEOUT "120 * ${BALLPLATE_TEST_TIMEOUT_SCALE}")

# The operator's window, under Qt's offscreen platform: one executable per file, one CTest per
# case (Gui.<case>), so a failure names its case and cases run in parallel.
find_package(Qt5 5.15 REQUIRED COMPONENTS Test)
function(ballplate_gui_test name file)
  # Every case in the file is listed, so none is left out of the suite unseen.
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/${file} gui_source)
  string(REGEX MATCHALL "\n    void [A-Za-z0-9_]+\\(\\) {" gui_slots "${gui_source}")
  foreach(gui_slot ${gui_slots})
    string(REGEX REPLACE "\n    void ([A-Za-z0-9_]+).*" "\\1" gui_slot "${gui_slot}")
    if(NOT gui_slot IN_LIST ARGN AND NOT gui_slot MATCHES "^(init|cleanup)")
      message(FATAL_ERROR "${file}: the case ${gui_slot} is not listed for CTest")
    endif()
  endforeach()
  add_executable(${name} ${file} gui/gui_fixture.hpp)
  set_target_properties(${name} PROPERTIES AUTOMOC ON)
  target_link_libraries(${name} PRIVATE ballplate_gui Qt5::Test)
  target_compile_definitions(${name} PRIVATE BALLPLATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  foreach(gui_case ${ARGN})
    add_test(NAME Gui.${gui_case} COMMAND ${name} ${gui_case})
    set_tests_properties(Gui.${gui_case} PROPERTIES
      ENVIRONMENT "QT_QPA_PLATFORM=offscreen;HOME=${BALLPLATE_TEST_HOME};XDG_CONFIG_HOME=${PROJECT_BINARY_DIR}/gui-test-config;XDG_DATA_HOME=${BALLPLATE_TEST_HOME}/.local/share;XDG_RUNTIME_DIR=${PROJECT_BINARY_DIR}/gui-test-runtime;BALLPLATE_SCREENSHOTS=${PROJECT_BINARY_DIR}/screenshots"
      TIMEOUT ${BALLPLATE_GUI_TIMEOUT})
  endforeach()
endfunction()
ballplate_gui_test(gui_tests gui/gui_test.cpp
  startsOnTheTwinAndBalances fitsALaptopScreen gainChangeReachesTheLoop
  manualTiltMovesThePlateOnlyWithTheControllerOff wizardCalibratesOnRenderedViews
  stepAndPushTestATuning theLoopRunsOnWhileTheWindowIsBusy writesPanelScreenshots
  takesTheLevelOverFramesAndShowsItsSpread tunesFromTheModelOnlyWhenApplied loadsAGainsFileWhole
  theTuningPanelSaysWhereTheRigFileIsNotTheTwins controlPanelShowsAndSetsThePredictionAndTheTurns
  detectionSaysWhatToDoAndWarnsOfAPartBall)
ballplate_gui_test(gui_motion_tests gui/gui_motion_test.cpp
  pathGeneratorDrivesTheSetpoint plotsScrollPauseAndTimeAStep plotsZoomPanReadAndAutoscale
  settlingIsForStepsNotPaths settlingStartsAfreshWithANewSource
  setpointChangesArePlannedMovesUnlessPlain aDrawnPathSaysWhatItsLapsTaught)
ballplate_gui_test(gui_top_view_tests gui/gui_top_view_test.cpp
  topViewClickMovesTheSetpoint topViewClicksBuildAndRunASequence
  topViewPreviewsAMovesDurationBeforeTheClick topViewSequencesRunPathsRoundClickedPoints
  topViewTargetNumbersAreReadable)
ballplate_gui_test(gui_layout_tests gui/gui_layout_test.cpp
  theDefaultLayoutFitsEachScreen viewResetLayoutBringsTheDefaultBack)
ballplate_gui_test(gui_safety_tests gui/gui_safety_test.cpp
  escapeStopsThePlateUntilCleared theModeSelectorShowsWhatTheLoopRuns spinBoxesApplyOnEnterOnly
  aValueCutToItsRangeSaysSoAndAnAppliedOneIsAcknowledged theWheelChangesNothingWithoutFocus
  aBallThatFallsOffIsAnnounced aMissingCameraIsReportedAndTheTwinCarriesOn
  aMissingSerialPortIsReported closingLevelsThePlate stopKeysFollowTheRule
  theStopButtonStaysLiveBesideEveryDialog theFlashDialogWithNoPortSaysSoAndOffersRefresh
  helpSaysTheKeysTheManualAndTheVersion)
ballplate_gui_test(gui_files_tests gui/gui_files_test.cpp
  badProfileIsRefusedWithAMessage recordsTelemetry streamsTelemetryOverUdp takesSetpointsOverUdp
  restoresTheLastSession
  playsARecordedVideoBack aRecordingSaysWhatItCameFromAndPlaysWithItsCamera
  thePlateCrossSaysWhyThePlateIsNotSeen
  aProfileBringsItsLevelReferenceToTheCamera
  commissionsATwinAndWritesTheFilesOnlyWhenAsked commissioningStopsOnItsStopButton
  theWindowsTwinIsTheTwinFilesRig
  commissioningTheRealRigNeedsItFreeAndALevelAndNamesAMissingCamera)
# Designs gains from about 800 twin runs on the core the loop leaves it: 100–120 s beside the
# other tests on two cores, so the usual safety net would cut it off on a busy machine.
math(EXPR BALLPLATE_TUNING_GUI_TIMEOUT "3 * ${BALLPLATE_GUI_TIMEOUT}")
set_tests_properties(Gui.tunesFromTheModelOnlyWhenApplied PROPERTIES
  TIMEOUT ${BALLPLATE_TUNING_GUI_TIMEOUT})
# Commissions a whole twin through its camera on the core the loop leaves: 94 s beside the other
# tests on two cores, over 120 s when something else shares them.
set_tests_properties(Gui.commissionsATwinAndWritesTheFilesOnlyWhenAsked PROPERTIES
  TIMEOUT ${BALLPLATE_TUNING_GUI_TIMEOUT})

# The command line, run as a user would run it.
add_executable(cli_tests cli/cli_commission_test.cpp cli/cli_kinematics_test.cpp
  cli/cli_options_test.cpp cli/cli_sim_test.cpp cli/cli_vision_test.cpp)
target_link_libraries(cli_tests PRIVATE ballplate_core GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(cli_tests PRIVATE BALLPLATE_EXE="$<TARGET_FILE:ballplate>"
  BALLPLATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_tests ballplate)
gtest_discover_tests(cli_tests DISCOVERY_TIMEOUT 30
  PROPERTIES ENVIRONMENT "HOME=${BALLPLATE_TEST_HOME}")

# Benchmarks: built with everything, run by hand (see docs/), never timed in unit tests.
find_package(benchmark REQUIRED)
add_executable(kinematics_bench bench/kinematics_bench.cpp)
target_link_libraries(kinematics_bench PRIVATE ballplate_core benchmark::benchmark)
set_target_properties(kinematics_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
add_executable(vision_bench bench/vision_bench.cpp)
target_link_libraries(vision_bench PRIVATE ballplate_core benchmark::benchmark)
set_target_properties(vision_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(motion_bench bench/motion_bench.cpp)
target_link_libraries(motion_bench PRIVATE ballplate_core)
set_target_properties(motion_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
add_executable(tuning_bench bench/tuning_bench.cpp)
target_link_libraries(tuning_bench PRIVATE ballplate_core)
set_target_properties(tuning_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
add_executable(telemetry_bench bench/telemetry_bench.cpp)
target_link_libraries(telemetry_bench PRIVATE ballplate_core benchmark::benchmark)
target_compile_definitions(telemetry_bench PRIVATE BALLPLATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(telemetry_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(gui_rate_bench bench/gui_rate_bench.cpp)
target_link_libraries(gui_rate_bench PRIVATE ballplate_gui Qt5::Test)
set_target_properties(gui_rate_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

# The .deb installs and runs from a scratch root (needs the firmware's hex in the package).
if(TARGET firmware)
  add_test(NAME Package.InstallsAndRunsFromAScratchRoot
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/package_test.sh ${PROJECT_BINARY_DIR}
      ${PROJECT_SOURCE_DIR})
endif()

# The core modules depend one way only (kinematics below control, vision below the twin, …).
add_test(NAME ModuleGraphIsOneWay
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/module_graph.cmake)

# CI must run exactly the README's test command.
add_test(NAME ReadmeTestCommandIsWhatCiRuns
  COMMAND sh -c "grep -Fx \"$(tail -n 1 .ci/run)\" README.md"
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# Hardware in the loop: the real firmware on simavr with a PCA9685 model, over a pty.
find_path(SIMAVR_INCLUDE simavr/sim_avr.h)
find_library(SIMAVR_LIBRARY simavr)
find_library(SIMAVR_PARTS_LIBRARY simavrparts)
if(TARGET firmware AND SIMAVR_INCLUDE AND SIMAVR_LIBRARY)
  add_library(simulated_uno STATIC hil/simulated_uno.cpp hil/pca9685_model.cpp)
  target_include_directories(simulated_uno PUBLIC hil ${SIMAVR_INCLUDE})
  # `pkg-config simavr` is broken on Debian 12: link the libraries directly.
  target_link_libraries(simulated_uno PUBLIC ballplate_core ${SIMAVR_PARTS_LIBRARY} ${SIMAVR_LIBRARY}
    elf Threads::Threads util)
  # A simulated Uno runs in real time: it must not share the two cores with other tests, or
  # it falls behind the host's clock and replies come late (RUN_SERIAL).
  # The Uno's bootloader, built from the optiboot source Debian's arduino-core-avr ships, with
  # the Uno's settings (ATmega328P at 16 MHz, 115200 baud, the 512-byte boot section at 0x7E00)
  # but no LED flashes at start: with them, Debian's avr-gcc 5.4 makes it 530 bytes, over the
  # section (Debian's prebuilt optiboot_atmega328.hex spills past the flash for that reason).
  find_file(OPTIBOOT_SOURCE optiboot.c
    PATHS /usr/share/arduino/hardware/arduino/avr/bootloaders/optiboot NO_DEFAULT_PATH)
  set(BALLPLATE_OPTIBOOT_HEX ${PROJECT_BINARY_DIR}/firmware/optiboot_uno.hex)
  add_custom_command(OUTPUT ${BALLPLATE_OPTIBOOT_HEX}
    COMMAND ${AVR_GCC} -Os -fno-inline-small-functions -fno-split-wide-types -mshort-calls
      -mmcu=atmega328p -DF_CPU=16000000L -DBAUD_RATE=115200 -DLED_START_FLASHES=0
      -Wl,--section-start=.text=0x7e00 -Wl,--section-start=.version=0x7ffe -Wl,--relax
      -Wl,--gc-sections -nostartfiles -nostdlib -o optiboot_uno.elf ${OPTIBOOT_SOURCE}
    COMMAND avr-objcopy -O ihex -j .text -j .version optiboot_uno.elf optiboot_uno.hex
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/firmware
    DEPENDS ${OPTIBOOT_SOURCE} firmware
    COMMENT "Building the Uno's bootloader (optiboot) for the flashing tests")
  add_custom_target(optiboot_uno DEPENDS ${BALLPLATE_OPTIBOOT_HEX})

  add_executable(hil_tests hil/firmware_hil_test.cpp hil/cli_link_test.cpp hil/serial_rig_test.cpp
    hil/loop_safety_test.cpp hil/link_robustness_test.cpp hil/flash_test.cpp
    hil/commission_hil_test.cpp)
  target_link_libraries(hil_tests PRIVATE ballplate_core GTest::gtest_main simulated_uno)
  target_compile_definitions(hil_tests PRIVATE BALLPLATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(hil_tests DISCOVERY_TIMEOUT 30 PROPERTIES RUN_SERIAL TRUE
    ENVIRONMENT "HOME=${BALLPLATE_TEST_HOME}")
  target_compile_definitions(hil_tests PRIVATE BALLPLATE_FIRMWARE_ELF="${BALLPLATE_FIRMWARE_ELF}"
    BALLPLATE_FIRMWARE_HEX="${PROJECT_BINARY_DIR}/firmware/ballplate_firmware.hex"
    BALLPLATE_OPTIBOOT_HEX="${BALLPLATE_OPTIBOOT_HEX}" BALLPLATE_EXE="$<TARGET_FILE:ballplate>")
  add_dependencies(hil_tests firmware optiboot_uno ballplate)

  add_executable(gui_hil_tests gui/gui_hil_test.cpp gui/gui_fixture.hpp)
  set_target_properties(gui_hil_tests PROPERTIES AUTOMOC ON)
  target_link_libraries(gui_hil_tests PRIVATE ballplate_gui Qt5::Test simulated_uno)
  target_compile_definitions(gui_hil_tests PRIVATE BALLPLATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BALLPLATE_FIRMWARE_ELF="${BALLPLATE_FIRMWARE_ELF}" BALLPLATE_OPTIBOOT_HEX="${BALLPLATE_OPTIBOOT_HEX}")
  add_dependencies(gui_hil_tests firmware optiboot_uno)
  foreach(hil_case connectsDrivesAndDisconnects offersToWriteTheRigFilesSettings
      flashesWithProgressOffTheLoopsPort commissioningRefusesTheLoopsOwnRig)
    add_test(NAME GuiHil.${hil_case} COMMAND gui_hil_tests ${hil_case})
    set_tests_properties(GuiHil.${hil_case} PROPERTIES RUN_SERIAL TRUE TIMEOUT ${BALLPLATE_GUI_TIMEOUT}
      ENVIRONMENT "QT_QPA_PLATFORM=offscreen;HOME=${BALLPLATE_TEST_HOME};XDG_CONFIG_HOME=${PROJECT_BINARY_DIR}/gui-test-config;XDG_DATA_HOME=${BALLPLATE_TEST_HOME}/.local/share;XDG_RUNTIME_DIR=${PROJECT_BINARY_DIR}/gui-test-runtime")
  endforeach()

  add_executable(link_bench bench/link_bench.cpp)
  target_link_libraries(link_bench PRIVATE ballplate_core simulated_uno)
  target_compile_definitions(link_bench PRIVATE BALLPLATE_FIRMWARE_ELF="${BALLPLATE_FIRMWARE_ELF}")
  set_target_properties(link_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
  add_dependencies(link_bench firmware)
else()
  message(WARNING "simavr or avr-gcc missing: hardware-in-the-loop tests are not built")
endif()
