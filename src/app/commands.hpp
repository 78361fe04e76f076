#pragma once

#include <optional>
#include <string>

#include "ballplate/config/rig_config.hpp"
#include "ballplate/control/trajectory.hpp"
#include "ballplate/pipeline/setpoint_listener.hpp"
#include "cli_args.hpp"

namespace ballplate::app {

/// `ballplate ik`: servo angles for a tilt, as JSON.
int runIkCommand(int argc, char** argv);
/// `ballplate fk`: plate pose for three servo angles, as JSON.
int runFkCommand(int argc, char** argv);
/// `ballplate sim`: one closed-loop scenario on the digital twin, metrics as JSON.
int runSimCommand(int argc, char** argv);
/// `ballplate tune`: controller gains designed for a settling time and overshoot, as JSON.
int runTuneCommand(int argc, char** argv);
/// `ballplate commission`: the rig measured with its own camera, the twin fitted to it.
int runCommissionCommand(int argc, char** argv);
/// `ballplate ports`: the serial ports present, as JSON.
int runPortsCommand(int argc, char** argv);
/// `ballplate link --port P ACTION`: talk to the firmware for bench bring-up.
int runLinkCommand(int argc, char** argv);
/// `ballplate board --out DIR`: the printable plate sticker (PNG and SVG).
int runBoardCommand(int argc, char** argv);
/// `ballplate vision --source PATH --calib FILE`: the pipeline on recorded frames, as CSV.
int runVisionCommand(int argc, char** argv);
/// `ballplate render --scenario S --out DIR`: the twin's camera frames and their ground truth.
int runRenderCommand(int argc, char** argv);
/// `ballplate flash --port P`: the firmware onto an Uno with avrdude, then its version checked.
int runFlashCommand(int argc, char** argv);
/// `ballplate paths`: where shipped data and user files are, as JSON.
int runPathsCommand(int argc, char** argv);
/// What a headless run of the live pipeline measured.
struct LiveRun {
    unsigned long long ticks = 0;
    double wallS = 0.0, rateHz = 0.0, twinS = 0.0;
    double plateS = 0.0, ballS = 0.0, controlS = 0.0, sendS = 0.0, totalS = 0.0;  ///< medians
    double rmsM = 0.0;  ///< ball error over the second half
    bool fell = false;
    std::string setpoints;                           ///< where setpoints came from, if listened for
    std::optional<control::PathPoint> lastSetpoint;  ///< the last setpoint in force
};
/// The GUI's loop on the twin's rendered camera for `seconds` of twin time, holding the centre
/// or, with `listen`, the setpoints arriving there over UDP.
LiveRun runLive(const config::RigConfig& rig, double seconds, double speed,
                const std::optional<pipeline::ListenAddress>& listen = std::nullopt);
/// `ballplate live`: the GUI's pipeline on the twin, headless, with its rate and timings.
int runLiveCommand(int argc, char** argv);
/// `ballplate` with no display: the shipped scenarios on the twin, summarised.
int runHeadlessDemo(int argc, char** argv);

/// The rig from `--rig FILE` or the shipped calib/rig.json.
config::RigConfig loadRigFromArgs(const CliArgs& args);
/// The rig file --rig names, or the shipped one.
std::string rigPathFromArgs(const CliArgs& args);
/// Declares the options every rig-using command takes.
void declareRigOption(CliArgs& args);

}  // namespace ballplate::app
