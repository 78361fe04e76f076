// Commissioning through the real link: the firmware on the simulated Uno drives the PCA9685,
// whose outputs move the twin's servos; the twin's rendered camera is the rig's camera.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <deque>
#include <thread>

#include "ballplate/commission/commissioning.hpp"
#include "ballplate/config/data_paths.hpp"
#include "ballplate/pipeline/twin_setup.hpp"
#include "ballplate/rig/firmware_settings.hpp"
#include "ballplate/rig/serial_rig.hpp"
#include "ballplate/twin/camera_renderer.hpp"
#include "simulated_uno.hpp"

namespace ballplate::hil {
namespace {

using namespace std::chrono_literals;

// A camera watching a plate whose servos follow the simulated PCA9685's outputs, sampled every
// millisecond of the Uno's clock (the loop clock here): the frame rate and latency are the
// twin's, the pulses are whatever the firmware puts out.
class PlateOnTheUno : public pipeline::FrameFeed {
  public:
    PlateOnTheUno(SimulatedUno& uno, const config::RigConfig& rig, const twin::TwinParams& truth,
                  const pipeline::TwinAssets& assets)
        : uno_(uno),
          rig_(rig),
          twin_(rig, truth),
          renderer_(assets.camera, twin::CameraPose::twinCamera(rig.geometry.neutralHeightM),
                    assets.board),
          frameS_(1.0 / truth.cameraFps),
          latencyS_(truth.cameraLatencyS),
          startS_(uno.timeS()) {
        twin_.takeBallOff();
    }

    bool next(pipeline::Frame* frame) override {
        while (inFlight_.empty() || nextExposure_ * frameS_ <= inFlight_.front().availableS) {
            const double exposureS = nextExposure_ * frameS_;
            followUnoTo(exposureS);
            inFlight_.push_back(
                {renderer_.render(twin_.platePose()), exposureS, exposureS + latencyS_});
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
            while (uno_.timeS() - startS_ < stepTo && !uno_.crashed())
                std::this_thread::sleep_for(200us);
            std::array<double, 3> pulses{};
            for (int slot = 0; slot < 3; ++slot) {
                const double us = uno_.pca().pulseUs(rig_.servos[slot].channel);
                pulses[slot] = us > 0.0 ? us : std::nan("");  // an idle output moves nothing
            }
            twin_.writePulses(pulses);
            twin_.advanceTo(stepTo);
        }
    }

    SimulatedUno& uno_;
    config::RigConfig rig_;
    twin::DigitalTwin twin_;
    twin::CameraRenderer renderer_;
    double frameS_, latencyS_, startS_;
    long nextExposure_ = 0;
    std::deque<pipeline::Frame> inFlight_;
};

TEST(CommissionHil, ChecksLevelsAndTimesARigThroughTheFirmware) {
    const config::RigConfig rig = config::loadRigConfig(config::findDataFile("calib/rig.json"));
    const pipeline::TwinAssets assets = pipeline::loadTwinAssets();
    twin::TwinParams truth;
    truth.servoTrimErrorDeg = {1.0, -0.5, 0.3};
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    rig::SerialRigOptions options;
    options.bootWait = 1000ms;
    options.expectedSettings = rig::firmwareSettingsFor(rig);
    rig::SerialRig serial(uno.portPath(), options);
    ASSERT_TRUE(serial.activate()) << serial.health().lastError;
    PlateOnTheUno camera(uno, rig, truth, assets);
    commission::PlateProbe probe(camera, serial, rig, assets.board, assets.camera,
                                 camera.levelReference());
    const auto report = commission::commissionRig(
        probe, rig,
        {commission::Step::ServoCheck, commission::Step::Level, commission::Step::Timing},
        serial.health().roundTripS);
    serial.deactivate();
    ASSERT_TRUE(report.succeeded()) << report.failure;
    EXPECT_TRUE(report.servoCheck->allRight());
    // The trims against the horns' true errors, less the part common to all three.
    const double mean =
        (truth.servoTrimErrorDeg[0] + truth.servoTrimErrorDeg[1] + truth.servoTrimErrorDeg[2]) /
        3.0;
    double foundMean = 0.0;
    std::array<double, 3> found{};
    for (int leg = 0; leg < 3; ++leg) {
        found[leg] = report.after.servos[leg].hornLevelDeg - rig.servos[leg].hornLevelDeg;
        foundMean += found[leg] / 3.0;
    }
    for (int leg = 0; leg < 3; ++leg) {
        EXPECT_NEAR(found[leg] - foundMean, truth.servoTrimErrorDeg[leg] - mean, 0.15)
            << "servo " << leg + 1;
    }
    // The link adds its own delay to the twin's: at least the 100 Hz stream's and the line's.
    const commission::RigTiming& t = *report.timing;
    std::cout << "through the firmware: " << 1000 * t.actuatorDeadTimeS << " ms to motion, "
              << 1000 * t.cameraLatencyS << " ms camera, " << t.slewDegPerS << " deg/s\n";
    EXPECT_NEAR(t.cameraLatencyS, truth.cameraLatencyS, 0.010);
    EXPECT_GT(t.actuatorDeadTimeS, 0.5 / truth.pwmFrequencyHz);
    EXPECT_LT(t.actuatorDeadTimeS, 0.060);
    EXPECT_NEAR(t.slewDegPerS, truth.servoSpeedDegPerS, 0.10 * truth.servoSpeedDegPerS);
    // Commissioning ends with the plate commanded level; deactivate() levelled it through the
    // firmware.
    EXPECT_TRUE(waitOnUno(uno, 1.0, [&] {
        return std::abs(uno.pca().pulseUs(rig.servos[0].channel) - 1086.0) < 5.0;
    }));
}

}  // namespace
}  // namespace ballplate::hil
