#include "ballplate/vision/plate_tracker.hpp"

#include <cmath>
#include <iomanip>
#include <opencv2/calib3d.hpp>
#include <sstream>

namespace ballplate::vision {

PlateTracker::PlateTracker(const PlateTrackerSettings& settings) : settings_(settings) {}

cv::Vec3d PlateTracker::centreOf(const PlateObservation& o) const {
    cv::Matx33d r;
    cv::Rodrigues(o.rvec, r);
    const cv::Point3d& c = settings_.plateCentreInBoardM;
    return r * cv::Vec3d(c.x, c.y, c.z) + o.tvec;
}

std::string PlateTracker::implausible(const PlateObservation& o, double timeS) const {
    if (!o.found)
        return o.reason.empty() ? "no plate" : o.reason;
    if (o.corners < settings_.minCorners && !o.fromMarkers)
        return "too few corners";
    if (o.reprojectionPx > settings_.maxReprojectionPx)
        return "reprojection error too large";
    if (o.coverage < settings_.minCoverage)
        return "the " + std::string(o.fromMarkers ? "markers" : "corners") + " span " +
               std::to_string(static_cast<int>(std::lround(100 * o.coverage))) +
               " % of the board (a pose needs " +
               std::to_string(static_cast<int>(std::lround(100 * settings_.minCoverage))) +
               " %): too bunched or in a line to be sure of";
    if (lastGood_) {
        const std::string jump = impossibleMove(o, timeS);
        if (!jump.empty())
            return jump;
    }
    if (!(o.tiltSigmaDeg <= settings_.maxTiltSigmaDeg)) {
        std::ostringstream why;
        why << std::fixed << std::setprecision(1) << "the "
            << (o.fromMarkers ? "markers" : "corners") << " leave the tilt in doubt by "
            << o.tiltSigmaDeg << "° (a pose may leave " << settings_.maxTiltSigmaDeg
            << "°): the board is too small in the frame or too few of it is seen";
        return why.str();
    }
    return {};
}

std::string PlateTracker::impossibleMove(const PlateObservation& o, double timeS) const {
    const double dt = timeS - lastGoodS_;
    if (!(dt > 0.0))
        return "frame out of order";
    const cv::Vec3d a = o.normalInCamera();
    const cv::Vec3d b = lastGood_->normalInCamera();
    const double turnDeg =
        std::acos(std::min(1.0, a.dot(b) / (cv::norm(a) * cv::norm(b)))) * 180.0 / CV_PI;
    if (turnDeg / dt > settings_.maxTurnDegPerS)
        return "the plate cannot turn that fast";
    if (cv::norm(centreOf(o) - centreOf(*lastGood_)) / dt > settings_.maxShiftMPerS)
        return "the plate cannot move that fast";
    return {};
}

TrackedPlate PlateTracker::update(const PlateObservation& observation, double timeS) {
    TrackedPlate out;
    out.rejected = implausible(observation, timeS);
    if (out.rejected.empty()) {
        lastGood_ = observation;
        lastGoodS_ = timeS;
        out.state = TrackedPlate::State::Fresh;
        out.pose = observation;
        return out;
    }
    if (lastGood_ && timeS - lastGoodS_ <= settings_.holdS) {
        out.state = TrackedPlate::State::Held;
        out.pose = *lastGood_;
        return out;
    }
    lastGood_.reset();  // lost: the next plausible pose is taken without comparing to this one
    out.state = TrackedPlate::State::Lost;
    return out;
}

}  // namespace ballplate::vision
