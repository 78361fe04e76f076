#pragma once

#include <chrono>
#include <deque>

#include "ballplate/config/rig_config.hpp"
#include "ballplate/pipeline/frame_feed.hpp"
#include "ballplate/twin/camera_renderer.hpp"
#include "ballplate/twin/digital_twin.hpp"
#include "ballplate/twin/twin_rig.hpp"
#include "ballplate/vision/level_reference.hpp"

namespace ballplate::pipeline {

/// The digital twin as a live camera: each frame is the twin rendered at its exposure time and
/// handed over one camera latency later, at the camera's frame rate. The twin's clock is the
/// loop's clock, so control quality does not depend on how busy the computer is; `speed` only
/// says how the clock maps to the wall (1: real time, 0: as fast as the loop can go).
class TwinFeed : public FrameFeed {
  public:
    TwinFeed(const config::RigConfig& rig, const twin::TwinParams& params,
             const vision::PlateBoard& board, const vision::CameraCalibration& camera,
             double speed = 1.0);

    bool next(Frame* frame) override;
    std::string name() const override { return "digital twin"; }
    FeedKind kind() const override { return FeedKind::Twin; }

    /// The Rig seam into the twin (pulses arrive after the link latency).
    twin::TwinRig& rig() { return rig_; }
    /// The twin itself (its true ball and plate, for tests and the twin's truth in snapshots).
    const twin::DigitalTwin& twin() const { return twin_; }
    /// A finger flick: adds this velocity to the ball.
    void pushBall(double dvxMps, double dvyMps) { twin_.pushBall(dvxMps, dvyMps); }
    /// Puts the ball at rest at a plate point (also after it fell off).
    void placeBall(double xM, double yM);
    /// The channels the twin's firmware drives each servo's pulse on (after a rig file's
    /// channels were corrected).
    void setDriverChannels(const std::array<int, 3>& channelOfServo) {
        twin_.setDriverChannels(channelOfServo);
    }
    /// Lifts the ball off the plate: the camera sees the plate alone.
    void takeBallOff() { twin_.takeBallOff(); }
    /// Calibration: the camera sees the printed board moved by hand through a sequence of held
    /// poses instead of the plate (and no ball), as an operator would do in front of a camera.
    void setHandHeldBoard(bool on);
    /// Whether the camera is being shown the hand-held board.
    bool handHeldBoard() const { return handHeld_; }
    /// The twin clock's pace against the wall (1 real time, 0 unpaced); throws
    /// std::invalid_argument if negative or not finite.
    void setSpeed(double speed);
    /// How the twin's camera sees a truly level plate (its servos at neutral ticks are not
    /// quite level, so a captured reference would be off by their rounding).
    vision::LevelReference levelReference() const;

  private:
    cv::Mat renderNow() const;
    kinematics::PlatePose handHeldPose(double timeS) const;
    void pace(double loopTimeS);

    twin::DigitalTwin twin_;
    twin::TwinRig rig_;
    twin::CameraRenderer renderer_;
    double ballRadiusM_;
    double neutralHeightM_;
    double frameS_;
    double latencyS_;
    long nextExposure_ = 0;
    std::deque<Frame> inFlight_;  // exposed, not yet delivered (latency > frame period)
    bool handHeld_ = false;
    double handHeldStartS_ = 0.0;
    double speed_;
    std::chrono::steady_clock::time_point wallStart_;
    double loopStartS_ = 0.0;
};

}  // namespace ballplate::pipeline
