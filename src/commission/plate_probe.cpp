#include "ballplate/commission/plate_probe.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <stdexcept>
#include <thread>
#include <vector>

#include "ballplate/common/units.hpp"
#include "ballplate/kinematics/inverse_kinematics.hpp"
#include "ballplate/rig/alarm.hpp"

namespace ballplate::commission {

PlateProbe::PlateProbe(pipeline::FrameFeed& feed, rig::Rig& rig, const config::RigConfig& rigConfig,
                       const vision::PlateBoard& board, const vision::CameraCalibration& camera,
                       const vision::LevelReference& level)
    : feed_(feed),
      rig_(rig),
      rigConfig_(rigConfig),
      pwm_(rigConfig.pwmFrequencyHz, rigConfig.pca9685OscillatorHz),
      tracker_(board, camera, vision::BallDetectorSettings{}),
      level_(level),
      upInCamera_(level.boardToCamera * cv::Vec3d(0, 0, -1)),
      plateCentreInBoard_(board.plateCentreInBoardM.x, board.plateCentreInBoardM.y, 0.0) {
    tracker_.setLevelNormal(upInCamera_);
}

void PlateProbe::command(const std::array<double, 3>& pulsesUs) {
    commanded_ = pulsesUs;
    haveCommand_ = true;
    commandedAtS_ = nowS_;
    rig_.write(pulsesUs, nowS_);
}

double PlateProbe::rawHeightM(const vision::PlateObservation& plate) const {
    cv::Matx33d rotation;
    cv::Rodrigues(plate.rvec, rotation);
    const cv::Vec3d centre = rotation * plateCentreInBoard_ + plate.tvec;
    return upInCamera_.dot(centre);
}

void PlateProbe::setStopCheck(std::function<bool()> stop) {
    stop_ = std::move(stop);
    refusedAtStart_ = rig_.health().refused;
}

bool PlateProbe::holdWhile(const std::function<bool()>& wait) {
    const std::array<double, 3> held = commanded_;
    const bool send = haveCommand_;
    std::atomic<bool> done{false};
    std::thread keeper([&] {
        const auto start = std::chrono::steady_clock::now();
        while (!done && send) {
            const double sinceS =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            rig_.write(held, nowS_ + sinceS);
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
    });
    bool answer = false;
    try {
        answer = wait();
    } catch (...) {
        done = true;
        keeper.join();
        throw;
    }
    done = true;
    keeper.join();
    return answer;
}

PlateReading PlateProbe::next() {
    if (stop_ && stop_())
        throw StoppedByOperator();
    if (stop_) {
        const rig::RigHealth health = rig_.health();
        if (health.alarm != 0) {
            throw std::runtime_error("the firmware is in alarm " + std::to_string(health.alarm) +
                                     " (" + rig::alarmMeaning(health.alarm) +
                                     "): the plate is not where it was told");
        }
        if (health.refused > refusedAtStart_) {
            throw std::runtime_error("the firmware refused " +
                                     std::to_string(health.refused - refusedAtStart_) +
                                     " setpoints: the plate is not where it was told");
        }
    }
    pipeline::Frame frame;
    PlateReading reading;
    if (!feed_.next(&frame)) {
        reading.problem = "the camera gave no more frames";
        reading.feedEnded = true;
        return reading;
    }
    ++frames_;
    nowS_ = frame.availableS;
    reading.exposureS = frame.exposureS;
    reading.availableS = frame.availableS;
    if (haveCommand_)
        rig_.write(commanded_, nowS_);  // a streaming rig wants its setpoint again

    const vision::PlateInFrame plate = tracker_.plate(frame.image, frame.exposureS);
    if (plate.tracked.state != vision::TrackedPlate::State::Fresh) {
        reading.problem = plate.problem.empty() ? "the plate is not seen" : plate.problem;
        return reading;
    }
    reading.tilt = level_.tiltOf(plate.usable);
    reading.cameraHeightM = rawHeightM(plate.usable);
    const double neutral = rigConfig_.geometry.neutralHeightM;
    reading.heightM = datum_ ? neutral + reading.cameraHeightM - *datum_ : neutral;
    reading.seen = true;
    const auto ik = kinematics::solveExactIk(rigConfig_.geometry, reading.tilt, reading.heightM);
    if (ik) {
        reading.anglesKnown = true;
        reading.servoRad = ik.value().servoRad;
    } else {
        reading.problem = "the plate's pose has no horn angles: " + ik.error();
    }
    const vision::BallObservation ball = tracker_.ball(frame.image, plate.usable);
    reading.ballSeen = ball.found;
    reading.ballXM = ball.plateM.x;
    reading.ballYM = ball.plateM.y;
    return reading;
}

Result<StillReading> PlateProbe::still(double settleS, int frames, bool asNeutralHeight) {
    const double until = nowS_ + settleS;
    int misses = 0;
    while (nowS_ < until) {
        const PlateReading reading = next();
        if (reading.feedEnded)
            return Result<StillReading>::failure(reading.problem);
    }
    std::vector<PlateReading> seen;
    std::string lastProblem;
    // Half the frames may be refused (a ball over the markers), no more.
    while (static_cast<int>(seen.size()) < frames) {
        PlateReading reading = next();
        if (reading.seen) {
            seen.push_back(reading);
            continue;
        }
        lastProblem = reading.problem;
        if (reading.feedEnded || ++misses > frames)
            return Result<StillReading>::failure("the camera cannot see the plate: " + lastProblem);
    }
    StillReading out;
    out.frames = frames;
    Eigen::Vector3d normalSum = Eigen::Vector3d::Zero();
    double heightSum = 0.0;
    for (const PlateReading& r : seen) {
        normalSum += kinematics::tiltNormal(r.tilt);
        heightSum += r.cameraHeightM;
    }
    const double cameraHeightM = heightSum / frames;
    if (asNeutralHeight)
        datum_ = cameraHeightM;
    const Eigen::Vector3d meanNormal = normalSum.normalized();
    out.tilt = kinematics::tiltFromNormal(meanNormal);
    out.heightM = rigConfig_.geometry.neutralHeightM + (datum_ ? cameraHeightM - *datum_ : 0.0);
    double squares = 0.0;
    for (const PlateReading& r : seen) {
        const double angle =
            kinematics::angleBetweenRad(kinematics::tiltNormal(r.tilt), meanNormal);
        squares += angle * angle;
    }
    out.spreadDeg = radToDeg(std::sqrt(squares / frames));
    const auto ik = kinematics::solveExactIk(rigConfig_.geometry, out.tilt, out.heightM);
    out.anglesKnown = ik.ok();
    if (ik)
        out.servoRad = ik.value().servoRad;
    else
        out.anglesProblem = "the plate's pose has no horn angles: " + ik.error();
    return Result<StillReading>::success(out);
}

void PlateProbe::planWork(int units) {
    planned_ = units;
    done_ = 0;
    plannedAtS_ = nowS_;
    if (progress_)
        progress_(done_, planned_, 0.0);
}

void PlateProbe::unitDone() {
    done_ = std::min(done_ + 1, planned_);
    if (progress_)
        progress_(done_, planned_, nowS_ - plannedAtS_);
}

}  // namespace ballplate::commission
