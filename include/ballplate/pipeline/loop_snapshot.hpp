#pragma once

#include <array>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ballplate/control/setpoint.hpp"
#include "ballplate/kinematics/plate_pose.hpp"
#include "ballplate/pipeline/frame_feed.hpp"
#include "ballplate/pipeline/loop_settings.hpp"
#include "ballplate/rig/rig.hpp"
#include "ballplate/safety/arming.hpp"
#include "ballplate/vision/camera_calibration.hpp"
#include "ballplate/vision/level_reference.hpp"

namespace ballplate::pipeline {

/// How long each stage of one tick took, in seconds.
struct StageTimings {
    double captureS = 0.0;  ///< waiting for and fetching the frame
    double plateS = 0.0;
    double ballS = 0.0;
    double controlS = 0.0;   ///< controller, IK and pulse planning
    double sendS = 0.0;      ///< handing pulses to the rig
    double totalS = 0.0;     ///< the tick's work without the wait for the frame
    double endToEndS = 0.0;  ///< exposure to pulses sent
};

/// What the loop's target is: a fixed point, a generated path, a drawn path or a sequence.
enum class TargetKind { Point, Path, DrawnPath, Sequence };

/// What the camera view draws over the image, already in image pixels.
struct ImageOverlay {
    std::vector<std::vector<cv::Point2f>> markerCorners;  ///< when markers were searched for
    std::vector<cv::Point2f> boardCorners;  ///< the ChArUco corners the pose came from
    std::array<cv::Point2f, 4> axes{};      ///< origin, +x, +y, +z tips of the plate's axes
    bool axesValid = false;
    std::vector<cv::Point2f> plateOutline;
    bool ballFound = false;
    cv::Point2f ballCentre;
    float ballRadiusPx = 0.0f;
    float ballExpectedRadiusPx = 0.0f;  ///< the whole ball's, where it was found (0: unknown)
    bool setpointValid = false;
    cv::Point2f setpoint;
    std::vector<cv::Point2f> path;
};

/// The loop's state after one tick, posted to the GUI (which only ever reads it).
struct LoopSnapshot {
    unsigned long long tick = 0;
    double timeS = 0.0;  ///< the loop's clock when the pulses went out
    cv::Mat frame;       ///< the camera image (BGR), shared, never written after posting
    std::shared_ptr<const vision::CameraCalibration> camera;  ///< the calibration in use
    cv::Mat mask;                                             ///< the ball mask, when asked for
    ImageOverlay overlay;
    std::string source;  ///< the feed's name, for people
    /// Where the fixed setpoint comes from when not the operator: "UDP 127.0.0.1:9871: …".
    std::string setpointSource;
    FeedKind feedKind = FeedKind::Twin;
    bool plateFound = false;
    std::string plateProblem;
    cv::Vec3d plateRvec, plateTvec;
    bool measuredTiltValid = false;  ///< a level reference exists and the plate is in sight
    kinematics::Tilt measuredTilt;   ///< the plate's tilt from the image, against level
    /// The level reference in use (on the twin its own), with how many frames made it and
    /// their spread.
    std::optional<vision::LevelReference> levelReference;
    int levelCaptureFrames = 0;  ///< poses collected by a level capture under way
    /// The camera's corner noise a level capture measured (median fit of its still poses).
    std::optional<double> cornerNoisePx;
    double poseFitLimitPx = 0.0;      ///< the largest fit a pose may have now (from the noise)
    std::string levelCaptureProblem;  ///< why the last level capture was dropped, if it was
    bool ballFound = false;
    std::string ballProblem;
    double ballXM = 0.0, ballYM = 0.0;
    control::Setpoint setpoint;   ///< the operator's target (or the path's point)
    control::Setpoint reference;  ///< what the loops aim at now: the planned move's point
    double moveDurationS = 0.0;   ///< the planned move toward the target (0: none)
    double moveLeftS = 0.0;       ///< how much of it is still to run
    /// The loop's delay as the controller last saw it (camera latency and actuation): a new
    /// move is planned as gently as that asks (MoveLimits::forLoopDelay).
    double moveLoopDelayS = 0.0;
    /// The kind of target the loop runs (a sequence's own targets are in the fields below).
    TargetKind targetKind = TargetKind::Point;
    std::optional<control::TrajectorySpec> path;  ///< the generated path, when that runs
    int drawnPathPoints = 0;                      ///< the drawn path's points, when that runs
    double drawnPathSpeedMps = 0.0;
    /// Laps a generated path has learnt from; −1 when its laps are not learnt.
    int lapsLearnt = -1;
    double targetElapsedS = 0.0;      ///< since the target in force was taken up
    int sequenceTargets = 0;          ///< targets of the running sequence (0: none)
    int sequenceIndex = 0;            ///< the current one, from 0 (== count once finished)
    bool sequenceFinished = false;    ///< every target done or given up
    bool sequenceSucceeded = true;    ///< none gave up so far
    double sequenceTargetS = 0.0;     ///< time on the current target
    double sequenceElapsedS = 0.0;    ///< since the sequence started (its length once finished)
    LoopMode mode = LoopMode::Level;  ///< the mode the loop ran (Level while stopped)
    /// Why the loop stopped the plate (E-stop, a firmware alarm or reset, a failed camera);
    /// empty when it runs. The plate is held level until the operator clears it.
    std::string fault;
    /// True from a fault (or a connect) until the operator has chosen Level again: only then
    /// does Balance or Manual move the plate.
    bool stopped = false;
    safety::Arming arming = safety::Arming::Level;  ///< the loop's seat, as the supervisor has it
    std::string armingReason;                       ///< why, when not armed or level by choice
    kinematics::Tilt commandTilt;
    bool commandSaturated = false;
    std::string commandProblem;   ///< why the last command was not sent, if it was not
    std::string settingsProblem;  ///< why the latest settings were refused (the last good kept)
    std::array<double, 3> servoDeg{};
    std::array<double, 3> pulsesUs{};
    StageTimings timings;
    double fps = 0.0;  ///< ticks per second of loop clock, smoothed
    rig::RigHealth link;
    std::string rigName;                  ///< empty: no rig attached
    std::optional<rig::RigKind> rigKind;  ///< nothing: no rig attached
    bool twinBallOnPlate = true;          ///< the twin's truth (always true on the real rig)
    double twinBallXM = 0.0, twinBallYM = 0.0;
    kinematics::Tilt twinPlateTilt;  ///< the tilt the twin's plate really has
};

}  // namespace ballplate::pipeline
