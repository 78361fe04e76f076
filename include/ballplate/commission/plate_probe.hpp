#pragma once

#include <array>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>

#include "ballplate/actuation/pca9685_timing.hpp"
#include "ballplate/common/result.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/kinematics/geometry.hpp"
#include "ballplate/kinematics/plate_pose.hpp"
#include "ballplate/pipeline/frame_feed.hpp"
#include "ballplate/rig/rig.hpp"
#include "ballplate/vision/frame_tracker.hpp"
#include "ballplate/vision/level_reference.hpp"

namespace ballplate::commission {

/// Thrown out of a reading when the operator asked the run to stop.
struct StoppedByOperator : std::runtime_error {
    StoppedByOperator() : std::runtime_error("stopped by the operator") {}
};

/// What one camera frame says about the plate (and the ball, if one is on it).
struct PlateReading {
    double exposureS = 0.0;      ///< the frame's exposure time on the loop clock
    double availableS = 0.0;     ///< when the frame arrived
    bool seen = false;           ///< a fresh, believable plate pose in this frame
    bool feedEnded = false;      ///< the source has no more frames
    std::string problem;         ///< why not, when not seen
    kinematics::Tilt tilt;       ///< against the level reference
    double heightM = 0.0;        ///< plate centre height, on the probe's height datum
    double cameraHeightM = 0.0;  ///< the same along the level normal from the camera's origin
    bool anglesKnown = false;    ///< the pose has horn angles (servoRad is valid)
    kinematics::ServoAngles servoRad{};  ///< the horn angles that put the plate there (exact IK)
    bool ballSeen = false;
    double ballXM = 0.0, ballYM = 0.0;  ///< the ball on the plate, when seen
};

/// A still plate, averaged over frames.
struct StillReading {
    kinematics::Tilt tilt;
    double heightM = 0.0;
    bool anglesKnown = false;   ///< the mean pose has horn angles (servoRad is valid)
    std::string anglesProblem;  ///< why not
    kinematics::ServoAngles servoRad{};
    int frames = 0;
    double spreadDeg = 0.0;  ///< RMS of the frames' tilt about the mean
};

/// The camera as the commissioning's measuring instrument: it sends pulses to a rig and reads,
/// frame by frame, the plate's tilt, height and the horn angles that pose needs. Heights are
/// relative: a still reading taken as the datum is the neutral height (until one is, every
/// pose reads as at the neutral height), since a camera of unknown placement cannot see how
/// high the plate is.
class PlateProbe {
  public:
    PlateProbe(pipeline::FrameFeed& feed, rig::Rig& rig, const config::RigConfig& rigConfig,
               const vision::PlateBoard& board, const vision::CameraCalibration& camera,
               const vision::LevelReference& level);

    /// Sends these pulses (µs, servo 1 to 3 of the rig file) from the next frame on, re-sent
    /// with every frame; the PCA9685 rounds them to its ticks (see quantizedUs).
    void command(const std::array<double, 3>& pulsesUs);
    /// The pulse the PCA9685 really outputs for `pulseUs`.
    double quantizedUs(double pulseUs) const { return pwm_.quantizedUs(pulseUs); }
    /// The pulses last commanded.
    const std::array<double, 3>& commanded() const { return commanded_; }
    /// When the last command went out, on the loop clock.
    double commandedAtS() const { return commandedAtS_; }

    /// Reads the next frame; throws StoppedByOperator once `stop` (setStopCheck) says so.
    PlateReading next();
    /// Asked before every frame whether to stop (nothing: never). While one is set, a frame
    /// read with the rig in alarm, or after the rig refused setpoints, throws with the reason:
    /// a reading of a plate that did not get its command is no reading.
    void setStopCheck(std::function<bool()> stop);
    /// Runs `wait` (a question to the operator, which reads no frames) while the last command
    /// is re-sent every 20 ms from another thread, so a streaming rig's watchdog stays fed and
    /// the plate stays where it was told; returns what `wait` returns.
    bool holdWhile(const std::function<bool()>& wait);
    /// Lets `settleS` pass, then averages `frames` fresh readings; fails, saying why, when the
    /// plate is not seen in most of them. With `asNeutralHeight`, the plate's height now becomes
    /// the datum.
    Result<StillReading> still(double settleS, int frames, bool asNeutralHeight = false);
    /// Forgets the height datum (the rig file changed what "level" commands).
    void clearHeightDatum() { datum_.reset(); }
    /// Whether a still reading has set the height datum.
    bool hasHeightDatum() const { return datum_.has_value(); }
    /// The time of the last frame.
    double nowS() const { return nowS_; }
    /// Frames read so far.
    long frames() const { return frames_; }

    /// How a step's work goes: `done` of `planned` units (poses, ramps, rolls, corrections) in
    /// `elapsedS` of loop-clock time since the step planned it.
    using Progress = std::function<void(int done, int planned, double elapsedS)>;
    /// Where the progress goes (nothing: nowhere).
    void setProgress(Progress progress) { progress_ = std::move(progress); }
    /// A step plans `units` of work from now (an upper bound where it may finish early).
    void planWork(int units);
    /// One unit of the planned work is done.
    void unitDone();
    const config::RigConfig& rig() const { return rigConfig_; }

  private:
    double rawHeightM(const vision::PlateObservation& plate) const;

    pipeline::FrameFeed& feed_;
    rig::Rig& rig_;
    config::RigConfig rigConfig_;
    actuation::Pca9685Timing pwm_;
    vision::FrameTracker tracker_;
    vision::LevelReference level_;
    cv::Vec3d upInCamera_;
    cv::Vec3d plateCentreInBoard_;
    std::optional<double> datum_;  // raw height of the neutral plate
    std::array<double, 3> commanded_{};
    bool haveCommand_ = false;
    double commandedAtS_ = 0.0;
    double nowS_ = 0.0;
    long frames_ = 0;
    std::function<bool()> stop_;
    Progress progress_;
    int planned_ = 0, done_ = 0;
    double plannedAtS_ = 0.0;
    unsigned long long refusedAtStart_ = 0;
};

}  // namespace ballplate::commission
