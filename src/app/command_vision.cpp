#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <sstream>

#include "ballplate/common/reason_tally.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/config/data_paths.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/pipeline/recording_info.hpp"
#include "ballplate/pipeline/twin_setup.hpp"
#include "ballplate/twin/camera_renderer.hpp"
#include "ballplate/twin/closed_loop.hpp"
#include "ballplate/twin/scenario_camera.hpp"
#include "ballplate/vision/ball_detector.hpp"
#include "ballplate/vision/board_diagnosis.hpp"
#include "ballplate/vision/frame_source.hpp"
#include "ballplate/vision/frame_tracker.hpp"
#include "ballplate/vision/level_reference.hpp"
#include "ballplate/vision/plate_detector.hpp"
#include "commands.hpp"

namespace ballplate::app {
namespace {

constexpr const char* kVisionHelp =
    R"(usage: ballplate vision --source PATH [--calib FILE] [--csv FILE] [--board FILE] [--rig FILE]
                        [--level FILE | --capture-level FILE [--level-frames N]]
                        [--stills | --fps N]

Runs the plate and ball pipeline on a video file, a folder of images (.png, .jpg, .jpeg, .bmp,
.tif, .tiff, read in file-name order),
a camera (camera:N) or the twin's rendered camera running a scenario on the rig of --rig
(twin:SCENARIO, a file or built-in name, seen without --calib through the calibration it
renders with) and writes one CSV row per frame:
  frame,plate,alpha_deg,beta_deg,corners,reproj_px,ball,x_mm,y_mm,pose,corners_used,tilt_sigma_deg,reason
plate and ball are 1 or 0; x and y are the ball's contact point on the plate (the plate frame of calib/README.md:
origin at the plate centre, +x right, +y up). The tilt is relative to the level reference given
by --level (the plate's pose captured while commanded level), or else to a camera looking
straight down. --capture-level FILE averages the plate's pose over the first N frames that show
the board (--level-frames, 30 unless given; show the plate commanded level and still), stores it
as the level reference with its spread, and measures every frame's tilt against it; a source
that ends sooner writes nothing. Without --csv the rows go to standard output (and the capture's
summary to standard error). The frames are a stream, as the live loop sees them: the plate's pose
is tracked and gated (too few corners or markers, a poor fit, a turn or shift no plate makes
between frames at the source's frame rate, or --fps N for a folder, 30 unless given); with
--stills each frame is judged alone (photographs that are not a sequence). pose is corners, markers
(a pose from the markers alone), held (this frame's was refused or missing; the last one is
kept a moment for the ball) or none; corners_used counts the ChArUco corners of the pose used
this frame; tilt_sigma_deg is one standard deviation of the plate's tilt that the pose's points
leave (their scatter about the pose, through how firmly they fix its rotation); reason says why
a frame's pose was refused. Standard error ends with one line
counting the refusals by reason (those that differ only in their figures as one, with the range
the figures took). --calib may be left out for a recording the window made: the
calibration (and level reference) it was recorded with are read from the .json beside it.
)";

constexpr const char* kRenderHelp =
    R"(usage: ballplate render --scenario FILE|NAME --out DIR [--calib FILE] [--board FILE]

Runs the scenario on the digital twin, renders what its camera sees at the camera's frame rate
(DIR/frame_00000.png, …), and writes DIR/truth.csv in the columns `ballplate vision` prints, and
DIR/camera.yml, the calibration the frames were rendered with.
)";

// What render writes as the truth; vision adds how each pose came about.
constexpr const char* kCsvHeader =
    "frame,plate,alpha_deg,beta_deg,corners,reproj_px,ball,x_mm,y_mm\n";
constexpr const char* kVisionCsvHeader =
    "frame,plate,alpha_deg,beta_deg,corners,reproj_px,ball,x_mm,y_mm,"
    "pose,corners_used,tilt_sigma_deg,reason\n";

// Tilt (α, β) from a plate normal seen by a camera looking straight down (image x = plate +x).
kinematics::Tilt tiltSeenFromAbove(const cv::Vec3d& normalInCamera) {
    return kinematics::tiltFromNormal({normalInCamera[0], -normalInCamera[1], -normalInCamera[2]});
}

// Writes `text` to `path`: a regular file (or a new one) atomically, anything else (a pipe,
// /dev/stdout) straight; throws ConfigError naming the path if any byte did not go out.
void writeRows(const std::string& path, const std::string& text) {
    std::error_code error;
    const auto status = std::filesystem::status(path, error);
    if (!std::filesystem::exists(status) || std::filesystem::is_regular_file(status)) {
        config::writeFileAtomically(path, text);
        return;
    }
    std::ofstream file(path, std::ios::binary);
    file << text;
    file.flush();
    if (!file)
        throw config::ConfigError(path + ": write failed; the rows are lost");
}

void writeRow(std::ostream& out, int frame, bool plate, const kinematics::Tilt& tilt, int corners,
              double reprojPx, bool ball, const cv::Point2d& ballM) {
    out << frame << ',' << int(plate) << ',' << radToDeg(tilt.alphaRad) << ','
        << radToDeg(tilt.betaRad) << ',' << corners << ',' << reprojPx << ',' << int(ball) << ','
        << 1000 * ballM.x << ',' << 1000 * ballM.y;
}

// A reason as one CSV cell: no separators or quotes inside.
std::string csvCell(std::string text) {
    std::replace(text.begin(), text.end(), ',', ';');
    std::replace(text.begin(), text.end(), '"', '\'');
    std::replace(text.begin(), text.end(), '\n', ' ');
    return text;
}

vision::PlateBoard boardFrom(const CliArgs& args) {
    return vision::loadPlateBoard(
        args.text("--board", config::findDataFile("calib/plate_board.json")));
}

// A camera, recording or folder; or "twin:SCENARIO", the twin's camera rendering that scenario
// on the rig of --rig, seen with the twin's own calibration and the board of --board.
std::unique_ptr<vision::FrameReader> openReader(const CliArgs& args) {
    const std::string& source = args.values("--source").at(0);
    if (source.rfind("twin:", 0) != 0)
        return std::make_unique<vision::FrameSource>(source);
    return std::make_unique<twin::ScenarioCamera>(
        loadRigFromArgs(args), twin::resolveScenario(source.substr(5)),
        pipeline::loadTwinAssets().camera, boardFrom(args));
}

// --calib's calibration; without it, the one a recording made by the window was recorded with
// (its info file beside it), and its level reference unless --level or --capture-level.
vision::CameraCalibration calibrationFor(const CliArgs& args,
                                         std::optional<vision::LevelReference>* level) {
    if (args.has("--calib"))
        return vision::loadCameraCalibration(args.values("--calib").at(0));
    const std::string& source = args.values("--source").at(0);
    if (source.rfind("twin:", 0) == 0)
        return pipeline::loadTwinAssets().camera;  // the calibration its frames are rendered with
    const auto info = pipeline::recordingInfoBeside(source);
    if (!info || !info->calibration)
        throw UsageError("--calib FILE is needed: " + source +
                         " has no recording info beside it (" +
                         pipeline::recordingInfoPath(source) + ") naming its calibration");
    std::cerr << "ballplate vision: using the calibration " << source << " was recorded with ("
              << (info->calibration->file.empty() ? "made in the window" : info->calibration->file)
              << ")";
    if (!*level && !args.has("--capture-level") && info->levelReference) {
        *level = info->levelReference;
        std::cerr << " and its level reference";
    }
    std::cerr << "\n";
    return *info->calibration;
}

}  // namespace

int runVisionCommand(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::cout << kVisionHelp;
        return 0;
    }
    CliArgs args;
    args.option("--source", 1)
        .option("--calib", 1)
        .option("--csv", 1)
        .option("--board", 1)
        .option("--level", 1)
        .option("--capture-level", 1)
        .option("--level-frames", 1)
        .option("--stills", 0)
        .option("--fps", 1);
    declareRigOption(args);
    args.parse(argc, argv, 2);
    const vision::PlateBoard board = boardFrom(args);
    std::optional<vision::LevelReference> level;
    if (args.has("--level"))
        level = vision::loadLevelReference(args.values("--level").at(0));
    const vision::CameraCalibration calibration = calibrationFor(args, &level);
    const std::unique_ptr<vision::FrameReader> reader = openReader(args);
    vision::FrameReader& source = *reader;
    // The rows are kept until the run has succeeded: a failed run leaves an existing file as
    // it was, and the file is written whole (or the failure told) at the end.
    std::ostringstream rows;
    std::ostream& out = args.has("--csv") ? static_cast<std::ostream&>(rows) : std::cout;
    out << kVisionCsvHeader << std::setprecision(6);

    const bool capturing = args.has("--capture-level");
    const int levelFrames = static_cast<int>(
        args.has("--level-frames") ? args.wholeIn("--level-frames", 1, 10000) : 30);
    const bool stills = args.has("--stills");
    if (stills && args.has("--fps"))
        throw UsageError("--stills judges each frame alone: it takes no --fps");
    const double fps = args.has("--fps")            ? args.number("--fps")
                       : source.obtainedFps() > 0.0 ? source.obtainedFps()
                                                    : 30.0;
    if (!(fps > 0.0 && fps <= 1000.0))
        throw UsageError("--fps must be within (0, 1000]");
    struct Seen {
        vision::PlateInFrame plate;
        vision::BallObservation ball;
    };
    std::vector<Seen> waiting;  // frames seen before the level they are measured against
    std::vector<vision::PlateObservation> levelPoses;
    int index = 0, plates = 0, balls = 0;
    ReasonTally refusals;
    auto write = [&](const Seen& seen) {
        const vision::PlateObservation& fresh = seen.plate.tracked.pose;
        const bool used = seen.plate.tracked.state == vision::TrackedPlate::State::Fresh;
        kinematics::Tilt tilt;
        if (used)
            tilt = level ? level->tiltOf(fresh) : tiltSeenFromAbove(fresh.normalInCamera());
        writeRow(out, index++, used, tilt, seen.plate.seen.corners,
                 seen.plate.seen.found ? seen.plate.seen.reprojectionPx : 0.0, seen.ball.found,
                 seen.ball.plateM);
        const char* pose = used ? (fresh.fromMarkers ? "markers" : "corners")
                           : seen.plate.tracked.usable() ? "held"
                                                         : "none";
        out << ',' << pose << ',' << (used ? fresh.corners : 0) << ',';
        if (used)
            out << fresh.tiltSigmaDeg;
        out << ',' << csvCell(used ? std::string() : seen.plate.problem) << '\n';
        plates += used;
        balls += seen.ball.found;
        if (!used)
            refusals.add(seen.plate.problem.empty() ? "no plate" : seen.plate.problem);
    };

    cv::Mat frame;
    long framesSeen = 0;
    cv::Mat probe;  // the frame with the most markers
    int probeMarkers = -1;
    std::unique_ptr<vision::FrameTracker> eye;
    auto tellLevel = [&] {
        if (eye && level)  // the print faces out along the board's −z
            eye->setLevelNormal(level->boardToCamera * cv::Vec3d(0, 0, -1));
    };
    while (source.next(&frame)) {
        if (!eye) {  // the camera's resolution is known with its first frame
            eye = std::make_unique<vision::FrameTracker>(board, calibration.scaledTo(frame.size()),
                                                         vision::BallDetectorSettings{});
            tellLevel();
        }
        if (stills)
            eye->reset();  // each photograph alone
        Seen seen;
        seen.plate = eye->plate(frame, framesSeen++ / fps);
        if (seen.plate.seen.markers > probeMarkers) {  // the frame to say why by, if need be
            probeMarkers = seen.plate.seen.markers;
            probe = frame.clone();
        }
        seen.ball = eye->ball(frame, seen.plate.usable);
        const bool stillCapturing = capturing && static_cast<int>(levelPoses.size()) < levelFrames;
        if (!stillCapturing) {
            write(seen);
            continue;
        }
        // A pose from the markers alone is degrees off in tilt: only full-board poses count.
        const bool fresh = seen.plate.tracked.state == vision::TrackedPlate::State::Fresh;
        if (fresh && !seen.plate.tracked.pose.fromMarkers)
            levelPoses.push_back(seen.plate.tracked.pose);
        waiting.push_back(seen);
        if (static_cast<int>(levelPoses.size()) == levelFrames) {
            const std::string path = args.values("--capture-level").at(0);
            level = vision::LevelReference::average(levelPoses);
            vision::saveLevelReference(path, *level);
            tellLevel();
            // The still plate's fits are this camera's corner noise: later poses are held to it.
            const double noisePx = vision::cornerNoisePx(levelPoses);
            eye->setCornerNoisePx(noisePx);
            (args.has("--csv") ? std::cout : std::cerr)
                << "{\"level_frames\": " << level->frames
                << ", \"level_spread_deg\": " << level->spreadDeg
                << ", \"corner_noise_px\": " << noisePx
                << ", \"pose_fit_limit_px\": " << eye->poseFitLimitPx() << "}\n";
            for (const Seen& s : waiting)
                write(s);
            waiting.clear();
        }
    }
    if (capturing && static_cast<int>(levelPoses.size()) < levelFrames) {
        throw config::ConfigError(args.values("--capture-level").at(0) + ": only " +
                                  std::to_string(levelPoses.size()) + " of " +
                                  std::to_string(levelFrames) +
                                  " frames showed the board before the source ended; no level "
                                  "reference written");
    }
    std::cerr << "ballplate vision: " << index << " frames, " << plates << " with a pose, "
              << refusals.total() << " without"
              << (refusals.total() > 0 ? ": " + refusals.summary() : std::string()) << "\n";
    if (args.has("--csv"))
        writeRows(args.values("--csv").at(0), rows.str());
    // A board file that does not match the print finds nothing in any frame: say why, not 0.
    if (index > 0 && plates == 0) {
        const std::string why =
            vision::diagnoseBoard(probe, board, calibration.scaledTo(probe.size()));
        throw config::ConfigError(args.values("--source").at(0) + ": no frame showed the board (" +
                                  board.describe() + ")" + (why.empty() ? "" : ": " + why));
    }
    if (args.has("--csv")) {
        std::cout << "{\"frames\": " << index << ", \"plate_found\": " << plates
                  << ", \"ball_found\": " << balls << "}\n";
    }
    return 0;
}

int runRenderCommand(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::cout << kRenderHelp;
        return 0;
    }
    CliArgs args;
    args.option("--scenario", 1).option("--out", 1).option("--calib", 1).option("--board", 1);
    declareRigOption(args);
    args.parse(argc, argv, 2);
    const config::RigConfig rig = loadRigFromArgs(args);
    const twin::Scenario scenario = twin::resolveScenario(args.values("--scenario").at(0));
    const vision::PlateBoard board = boardFrom(args);
    const vision::CameraCalibration camera = vision::loadCameraCalibration(
        args.text("--calib", config::findDataFile("calib/twin_camera.yml")));
    const std::string dir = args.values("--out").at(0);
    std::filesystem::create_directories(dir);

    const twin::SimRun run = twin::runClosedLoop(rig, scenario, control::defaultControllerGains());
    const twin::CameraRenderer renderer(
        camera, twin::CameraPose::twinCamera(rig.geometry.neutralHeightM), board);
    std::ofstream truth(dir + "/truth.csv");
    if (!truth)
        throw config::ConfigError(dir + "/truth.csv: cannot write");
    truth << kCsvHeader << std::setprecision(6);
    const int corners = (board.squaresX - 1) * (board.squaresY - 1);
    int frames = 0;
    for (const auto& frame : twin::cameraFrames(run, scenario.twin.cameraFps)) {
        const twin::SimSample& s = *frame.sample;
        char name[32];
        std::snprintf(name, sizeof name, "/frame_%05d.png", frames);
        if (!cv::imwrite(dir + name, twin::renderFrame(renderer, frame, rig.ballRadiusM)))
            throw config::ConfigError(dir + name + ": cannot write");
        writeRow(truth, frames++, true, {s.plate.alphaRad, s.plate.betaRad}, corners, 0.0,
                 frame.ballOnPlate, {s.ball.xM, s.ball.yM});
        truth << '\n';
    }
    vision::saveCameraCalibration(dir + "/camera.yml", camera);
    std::cout << "{\"frames\": " << frames << ", \"out\": \"" << dir << "\"}\n";
    return 0;
}

}  // namespace ballplate::app
