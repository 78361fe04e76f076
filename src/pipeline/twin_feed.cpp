#include "ballplate/pipeline/twin_feed.hpp"

#include <cmath>
#include <stdexcept>
#include <thread>

#include "ballplate/common/units.hpp"

namespace ballplate::pipeline {
namespace {

// Held poses of the hand-held board: tilted every way, turned, off-centre, nearer and farther,
// the variety a camera calibration needs. α°, β°, yaw°, x m, y m, height offset m.
constexpr double kHandHeldPoses[][6] = {{0, 0, 0, 0, 0, 0.0},
                                        {30, 0, 10, 0.05, 0.02, 0.02},
                                        {-30, 0, -15, -0.05, 0, -0.02},
                                        {0, 30, 20, 0, 0.05, 0.05},
                                        {0, -30, 35, 0.02, -0.05, -0.05},
                                        {25, 25, 5, 0.08, 0.06, 0.0},
                                        {-25, 25, 45, -0.08, 0.06, 0.04},
                                        {25, -25, -30, 0.08, -0.06, -0.04},
                                        {-25, -25, 60, -0.08, -0.06, 0.02},
                                        {15, -10, 80, 0.10, 0, 0.08},
                                        {-15, 10, -60, -0.10, 0, -0.06},
                                        {35, 10, 15, 0, 0.09, 0.0},
                                        {-10, -35, -45, 0, -0.09, 0.06},
                                        {10, 15, 90, 0.04, 0.04, -0.08}};
constexpr int kHandHeldCount = sizeof kHandHeldPoses / sizeof kHandHeldPoses[0];
constexpr double kHoldS = 1.2;  // still long enough for an automatic capture
constexpr double kMoveS = 0.8;

double smoothStep(double u) {
    return u * u * (3.0 - 2.0 * u);
}

}  // namespace

TwinFeed::TwinFeed(const config::RigConfig& rig, const twin::TwinParams& params,
                   const vision::PlateBoard& board, const vision::CameraCalibration& camera,
                   double speed)
    : twin_(rig, params),
      rig_(twin_),
      renderer_(camera, twin::CameraPose::twinCamera(rig.geometry.neutralHeightM), board),
      ballRadiusM_(rig.ballRadiusM),
      neutralHeightM_(rig.geometry.neutralHeightM),
      frameS_(1.0 / params.cameraFps),
      latencyS_(params.cameraLatencyS),
      speed_(speed) {
    setSpeed(speed);
    rig_.activate();
}

void TwinFeed::setSpeed(double speed) {
    if (!(speed >= 0.0) || !std::isfinite(speed))
        throw std::invalid_argument("twin speed must be a finite number >= 0");
    speed_ = speed;
    wallStart_ = std::chrono::steady_clock::now();
    loopStartS_ = twin_.timeS();
}

void TwinFeed::placeBall(double xM, double yM) {
    twin::BallState ball;
    ball.xM = xM;
    ball.yM = yM;
    twin_.setBall(ball);
}

void TwinFeed::setHandHeldBoard(bool on) {
    if (on && !handHeld_)
        handHeldStartS_ = twin_.timeS();
    if (!on && handHeld_)
        inFlight_.clear();  // frames of the board in hand would follow; the plate comes next
    handHeld_ = on;
}

kinematics::PlatePose TwinFeed::handHeldPose(double timeS) const {
    const double cycleS = kHoldS + kMoveS;
    const double t = std::fmod(std::max(0.0, timeS - handHeldStartS_), cycleS * kHandHeldCount);
    const int index = static_cast<int>(t / cycleS);
    const double inCycle = t - index * cycleS;
    const double u = inCycle < kHoldS ? 0.0 : smoothStep((inCycle - kHoldS) / kMoveS);
    const auto& a = kHandHeldPoses[index];
    const auto& b = kHandHeldPoses[(index + 1) % kHandHeldCount];
    auto mix = [&](int k) { return a[k] + u * (b[k] - a[k]); };
    return {degToRad(mix(0)), degToRad(mix(1)), degToRad(mix(2)),
            mix(3),           mix(4),           neutralHeightM_ + mix(5)};
}

vision::LevelReference TwinFeed::levelReference() const {
    return twin::levelSeenFrom(renderer_.pose());
}

cv::Mat TwinFeed::renderNow() const {
    if (handHeld_)
        return renderer_.render(handHeldPose(twin_.timeS()));
    if (!twin_.ballOnPlate())
        return renderer_.render(twin_.platePose());
    return renderer_.render(twin_.platePose(), {twin_.ball().xM, twin_.ball().yM}, ballRadiusM_);
}

void TwinFeed::pace(double loopTimeS) {
    if (speed_ <= 0.0)
        return;
    const auto due =
        wallStart_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>((loopTimeS - loopStartS_) / speed_));
    const auto now = std::chrono::steady_clock::now();
    // A loop that fell far behind (a breakpoint, a suspended laptop) starts afresh instead of
    // racing to catch up.
    if (now - due > std::chrono::milliseconds(500)) {
        wallStart_ = now;
        loopStartS_ = loopTimeS;
        return;
    }
    std::this_thread::sleep_until(due);
}

bool TwinFeed::next(Frame* frame) {
    // Expose every frame whose exposure comes before the oldest one in flight is delivered.
    while (inFlight_.empty() || nextExposure_ * frameS_ <= inFlight_.front().availableS) {
        const double exposureS = nextExposure_ * frameS_;
        rig_.advanceTo(std::max(exposureS, twin_.timeS()));
        inFlight_.push_back({renderNow(), exposureS, exposureS + latencyS_});
        ++nextExposure_;
    }
    *frame = std::move(inFlight_.front());
    inFlight_.pop_front();
    pace(frame->availableS);
    rig_.advanceTo(std::max(frame->availableS, twin_.timeS()));
    return true;
}

}  // namespace ballplate::pipeline
