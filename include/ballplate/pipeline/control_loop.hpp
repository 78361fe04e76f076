#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <optional>

#include "ballplate/actuation/pulse_planner.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/control/ball_controller.hpp"
#include "ballplate/control/move_planner.hpp"
#include "ballplate/pipeline/frame_feed.hpp"
#include "ballplate/pipeline/level_capture.hpp"
#include "ballplate/pipeline/loop_snapshot.hpp"
#include "ballplate/pipeline/setpoint_listener.hpp"
#include "ballplate/pipeline/target_runner.hpp"
#include "ballplate/pipeline/twin_feed.hpp"
#include "ballplate/safety/rig_watch.hpp"
#include "ballplate/safety/supervisor.hpp"
#include "ballplate/vision/frame_tracker.hpp"
#include "ballplate/vision/level_reference.hpp"

namespace ballplate::pipeline {

/// The planned-move limits the live loop uses on `rig` (nothing for plain steps), with its
/// servos as the twin's defaults know them until commissioning measures them.
std::optional<control::MoveLimits> moveLimitsFor(const config::RigConfig& rig, bool planned);

/// The capture → vision → control → rig pipeline, one frame per tick. Runs on one thread; the
/// settings come in as a whole value and each tick returns a snapshot of everything it did.
/// Nothing it sends to a servo is NaN or outside the servo's pulse range.
class ControlLoop {
  public:
    /// A loop on `feed` (the twin's rendered camera when `feed` is a TwinFeed, whose rig the
    /// loop then drives), looking for `board` through `camera`.
    ControlLoop(const config::RigConfig& rig, const vision::PlateBoard& board,
                const vision::CameraCalibration& camera, std::unique_ptr<FrameFeed> feed);
    ~ControlLoop();

    /// One frame through the pipeline; nullopt when the feed has ended. Throws
    /// config::ConfigError if the feed fails (the loop stays usable with another feed).
    std::optional<LoopSnapshot> tick(const LoopSettings& settings);

    /// Replaces the frame source (the twin stays the rig only if the new feed is a twin). With a
    /// real rig attached the source may change, but the rig is levelled and disarmed.
    void setFeed(std::unique_ptr<FrameFeed> feed);
    /// Drives this rig (a SerialRig), held by the loop's safety seat: it is levelled and
    /// disarmed until the operator chooses Level and then a mode, and it moves only while the
    /// feed is a live camera. On the twin's camera the twin runs beside it, held level too.
    void attachRig(std::unique_ptr<rig::Rig> rig);
    /// Levels and releases the attached rig, back to the twin (or none).
    void detachRig();
    /// Uses a new camera calibration from the next frame on (from the wizard).
    void setCalibration(const vision::CameraCalibration& camera);
    /// Takes the plate's pose as level, for measuring its tilt from the image: this frame's for
    /// `frames` 1, else the mean of the next `frames` whole-board poses while the plate is held
    /// where it is (the same command, controller off), with their spread; the capture is
    /// dropped, and says why, if the plate is moved first. Throws std::runtime_error if no plate is
    /// in sight now. A plate commanded anywhere but level is not taken: the snapshot's
    /// levelCaptureProblem names the commanded tilt. The twin's is taken by itself at the start.
    void captureLevelReference(int frames = 1);
    /// Forgets the plate's pose and the ball (the scene changed: a board held in front of the
    /// camera was taken away), so the next frame is searched afresh.
    void resetVision() {
        eye_.reset();
        lastUsablePlate_ = {};
    }
    /// Uses a level reference saved earlier for this camera (kept until the camera changes).
    void setLevelReference(const vision::LevelReference& level) {
        level_.use(level);
        tellEyeTheLevel();
    }
    /// The level reference in use, if any.
    const std::optional<vision::LevelReference>& levelReference() const {
        return level_.reference();
    }
    /// For shutdown: levels the plate on every rig (with the operator's trims), waits until the
    /// twin's servos are there, releases a camera and the serial rig.
    void levelAndStop();

    /// The loop's seat in the safety supervisor: its rig's arming and the stop that reaches it
    /// (seat()->stop(why) from any thread is the E-stop).
    const std::shared_ptr<safety::Seat>& seat() const { return seat_; }
    /// Stops the plate for `why`: controller off, plate level, until the operator clears it
    /// and then chooses Level (so a Balance left on does not restart by itself).
    void raiseFault(const std::string& why);
    /// The operator acknowledged the fault: clears it and the firmware's alarm.
    void clearFault();
    /// The operator chose the settings' mode just now: a plate held level since a connect or a
    /// clear takes it from the next tick (a latched stop does not; a real rig still moves only
    /// from a live camera).
    void operatorChoseMode() { seat_->choose(); }
    /// The fault in force, empty if none.
    std::string fault() const { return seat_->fault(); }
    /// With no frame source: sends level to the attached rig, so it is held, not left to the
    /// firmware's watchdog.
    void holdLevel();

    /// Takes fixed setpoints from `listener` from now on, in place of the operator's point (a
    /// path, drawn path or sequence still runs as chosen); null: the operator's point again.
    void listenForSetpoints(std::shared_ptr<SetpointListener> listener);
    /// The setpoint listener, if one is attached.
    const SetpointListener* setpointListener() const { return setpoints_.get(); }

    /// Whether there is a frame source (none after one failed without a fallback).
    bool hasFeed() const { return feed_ != nullptr; }
    /// The frame source, for people.
    std::string feedName() const { return feed_ ? feed_->name() : std::string("no source"); }
    /// The twin, if the feed is one (for the twin's push and place buttons), else null.
    TwinFeed* twinFeed() { return twin_; }
    /// The serial rig, if one is attached, else null.
    rig::Rig* attachedRig() { return attached_.get(); }
    /// The settings the loop runs on: the last valid ones it was given.
    const LoopSettings& settingsInForce() const { return good_; }
    /// The camera calibration the detectors use now.
    const vision::CameraCalibration& calibration() const { return camera_; }
    /// The gains the controller runs with now.
    const control::ControllerGains& gains() const { return controller_.gains(); }

  private:
    struct Command {
        kinematics::Tilt tilt;
        bool saturated = false;
        std::string problem;
    };
    Command decide(LoopMode mode, const control::BallMeasurement& ball,
                   const control::Setpoint& setpoint, double nowS);
    void send(const Command& command, double nowS, LoopSnapshot* snapshot);
    void applySettings(const LoopSettings& settings, LoopSnapshot* snapshot);
    void watchRig(double nowS);
    LoopMode effectiveMode();
    void perceive(const Frame& frame, LoopSnapshot* snapshot, vision::BallObservation* ball);
    void describe(const Frame& frame, LoopSnapshot* snapshot);
    void drawOverlay(const vision::PlateObservation& plate, const LoopSettings& settings,
                     LoopSnapshot* snapshot) const;
    std::vector<rig::Rig*> rigs();
    void primePlanner();
    void forgetPlate();
    void tellEyeTheLevel();
    // The target this tick: the operator's, its point replaced by the listener's latest.
    TargetSettings targetNow(double nowS, LoopSnapshot* snapshot);

    config::RigConfig rig_;
    vision::PlateBoard board_;
    vision::CameraCalibration camera_;
    std::shared_ptr<const vision::CameraCalibration> sharedCamera_;  // for snapshots
    kinematics::ReachableTilt reach_;
    std::unique_ptr<FrameFeed> feed_;
    TwinFeed* twin_ = nullptr;
    std::shared_ptr<rig::Rig> attached_;
    std::shared_ptr<safety::Seat> seat_;
    safety::RigWatch rigWatch_;
    LoopSettings good_;
    vision::BallDetectorSettings ballSettings_;  // what eye_ looks for, to spot a change
    vision::FrameTracker eye_;
    vision::PlateObservation lastUsablePlate_;
    bool plateFresh_ = false;  // the last frame's pose was its own, not one held over
    LevelCapture level_;
    control::BallController controller_;
    actuation::PulsePlanner planner_;
    kinematics::Tilt lastSentTilt_;
    kinematics::Tilt lastCommandTilt_;       // asked of the plate, before the servos' rounding
    LoopMode loggedMode_ = LoopMode::Level;  // the mode in force that the event log last heard
    TargetRunner target_;
    std::shared_ptr<SetpointListener> setpoints_;
    unsigned long long ticks_ = 0;
    double lastTickS_ = -1.0;
    double meanIntervalS_ = 0.0;
    double lastGoodNowS_ = 0.0;
};

}  // namespace ballplate::pipeline
