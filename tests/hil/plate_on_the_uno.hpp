#pragma once

#include <array>
#include <chrono>
#include <cmath>
#include <deque>
#include <mutex>
#include <thread>

#include "ballplate/config/json_fields.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/pipeline/frame_feed.hpp"
#include "ballplate/pipeline/twin_setup.hpp"
#include "ballplate/twin/camera_renderer.hpp"
#include "ballplate/twin/digital_twin.hpp"
#include "ballplate/vision/level_reference.hpp"
#include "simulated_uno.hpp"

namespace ballplate::hil {

// A camera watching a plate whose servos follow the simulated PCA9685's outputs, sampled every
// millisecond of the Uno's clock (the loop clock here): the frame rate and latency are the
// twin's, the pulses are whatever the firmware puts out.
class PlateOnTheUno : public pipeline::FrameFeed {
  public:
    PlateOnTheUno(SimulatedUno& uno, const config::RigConfig& rig, const twin::TwinParams& truth,
                  const pipeline::TwinAssets& assets)
        : uno_(&uno),
          rig_(rig),
          twin_(rig, truth),
          renderer_(assets.camera, twin::CameraPose::twinCamera(rig.geometry.neutralHeightM),
                    assets.board),
          frameS_(1.0 / truth.cameraFps),
          latencyS_(truth.cameraLatencyS),
          startS_(uno.timeS()) {
        twin_.takeBallOff();
    }
    /// Puts the ball at rest at (xM, yM) on the plate, as a person would (from the thread that
    /// reads the frames).
    void placeBall(double xM, double yM) {
        twin::BallState ball;
        ball.xM = xM;
        ball.yM = yM;
        twin_.setBall(ball);
    }
    /// The board plugged in now drives the plate (the plate and its clock carry on): from any
    /// thread, before the old board goes.
    void watch(SimulatedUno& next) {
        std::lock_guard<std::mutex> lock(unoMutex_);
        startS_ = next.timeS() - (uno_->timeS() - startS_);
        uno_ = &next;
    }
    /// Fails as an unplugged camera does (config::ConfigError) once `frames` have been read.
    void failAfter(long frames) { failAfter_ = frames; }

    bool next(pipeline::Frame* frame) override {
        if (failAfter_ >= 0 && delivered_ >= failAfter_)
            throw config::ConfigError("camera unplugged");
        ++delivered_;
        while (inFlight_.empty() || nextExposure_ * frameS_ <= inFlight_.front().availableS) {
            const double exposureS = nextExposure_ * frameS_;
            followUnoTo(exposureS);
            inFlight_.push_back(
                {twin_.ballOnPlate()
                     ? renderer_.render(twin_.platePose(), {twin_.ball().xM, twin_.ball().yM},
                                        rig_.ballRadiusM)
                     : renderer_.render(twin_.platePose()),
                 exposureS, exposureS + latencyS_});
            ++nextExposure_;
        }
        *frame = std::move(inFlight_.front());
        inFlight_.pop_front();
        followUnoTo(frame->availableS);
        return true;
    }
    std::string name() const override { return "the simulated Uno's plate"; }
    pipeline::FeedKind kind() const override { return pipeline::FeedKind::Camera; }
    vision::LevelReference levelReference() const {
        const cv::Matx33d boardToPlate(1, 0, 0, 0, -1, 0, 0, 0, -1);
        vision::LevelReference reference;
        reference.boardToCamera = renderer_.pose().rotation * boardToPlate;
        return reference;
    }

  private:
    // Runs the twin to `timeS` (since the feed started), its servos reading the PCA9685 as the
    // Uno's clock passes each millisecond.
    void followUnoTo(double timeS) {
        while (twin_.timeS() < timeS) {
            const double stepTo = std::min(timeS, twin_.timeS() + 0.001);
            while (unoTimeS() < stepTo)
                std::this_thread::sleep_for(std::chrono::microseconds(200));
            std::array<double, 3> pulses{};
            {
                std::lock_guard<std::mutex> lock(unoMutex_);
                for (int slot = 0; slot < 3; ++slot) {
                    const double us = uno_->pca().pulseUs(rig_.servos[slot].channel);
                    pulses[slot] = us > 0.0 ? us : std::nan("");  // an idle output moves nothing
                }
            }
            twin_.writePulses(pulses);
            twin_.advanceTo(stepTo);
        }
    }

    // The board's time since the feed started (infinite once it crashed: nothing to wait for).
    double unoTimeS() {
        std::lock_guard<std::mutex> lock(unoMutex_);
        return uno_->crashed() ? 1e300 : uno_->timeS() - startS_;
    }

    std::mutex unoMutex_;  // guards uno_ and startS_ against watch()
    SimulatedUno* uno_;
    config::RigConfig rig_;
    twin::DigitalTwin twin_;
    twin::CameraRenderer renderer_;
    double frameS_, latencyS_, startS_;
    long nextExposure_ = 0;
    long delivered_ = 0;
    long failAfter_ = -1;
    std::deque<pipeline::Frame> inFlight_;
};

}  // namespace ballplate::hil
