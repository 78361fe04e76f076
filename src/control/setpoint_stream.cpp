#include "ballplate/control/setpoint_stream.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "ballplate/common/units.hpp"

#include <Eigen/Dense>

namespace ballplate::control {
namespace {

// The fit takes the latest points of the stream: enough to average a joystick's jitter, few
// enough that a curve stays a curve over them.
constexpr std::size_t kFitPoints = 6;
// A frame's timing is not exact: the next point counts as overdue this much later still.
constexpr double kSlackS = 0.005;
// Points that bend round a larger radius than this are taken as a straight line.
constexpr double kStraightRadiusM = 1.0;
// Points that bend round a smaller radius than this make a turn, with nothing of a line.
constexpr double kTurningRadiusM = 0.25;

}  // namespace

void SetpointStream::note(PathPoint point, double timeS) {
    if (!points_.empty()) {
        const Noted& last = points_.back();
        if (last.point.xM == point.xM && last.point.yM == point.yM)
            return;
        // A jump or a pause starts a stream afresh.
        if (timeS - last.timeS > kMaxGapS ||
            std::hypot(point.xM - last.point.xM, point.yM - last.point.yM) > kMaxStepM)
            points_.clear();
    }
    points_.push_back({point, timeS});
    while (points_.size() > kFitPoints)
        points_.pop_front();
}

bool SetpointStream::flowing(double timeS, double frameS) const {
    if (points_.size() < static_cast<std::size_t>(kPoints))
        return false;
    // The frames a point is seen at put it up to half a frame off the steady rate.
    return timeS <= dueS() + 0.5 * frameS;
}

double SetpointStream::dueS() const {
    if (points_.size() < 2)
        return points_.empty() ? 0.0 : points_.back().timeS;
    const Steady steady = this->steady();
    return steady.lastS + steady.gapS + kSlackS;
}

SetpointStream::Steady SetpointStream::steady() const {
    // A stream comes at a steady rate but is seen only at the loop's frames, each point late by
    // up to a frame: the times the points were meant for lie on a line through their index.
    const int n = static_cast<int>(points_.size());
    const double meanIndex = 0.5 * (n - 1);
    double meanTimeS = 0.0;
    for (const Noted& p : points_)
        meanTimeS += p.timeS / n;
    double covariance = 0.0, variance = 0.0;
    for (int i = 0; i < n; ++i) {
        covariance += (i - meanIndex) * (points_[i].timeS - meanTimeS);
        variance += (i - meanIndex) * (i - meanIndex);
    }
    const double gapS = covariance / variance;
    return {meanTimeS - gapS * meanIndex, gapS, meanTimeS + gapS * meanIndex};
}

std::optional<SetpointStream::Turn> SetpointStream::turn() const {
    const int n = static_cast<int>(points_.size());
    if (n < 3)
        return std::nullopt;
    Eigen::MatrixXd circle(n, 3);
    Eigen::VectorXd squares(n);
    double meanX = 0.0, meanY = 0.0;
    for (const Noted& p : points_) {
        meanX += p.point.xM / n;
        meanY += p.point.yM / n;
    }
    for (int i = 0; i < n; ++i) {
        // About the points' mean, so the fit is well conditioned anywhere on the plate.
        const double x = points_[i].point.xM - meanX, y = points_[i].point.yM - meanY;
        circle.row(i) << x, y, 1.0;
        squares(i) = -(x * x + y * y);
    }
    const auto solver = circle.colPivHouseholderQr();
    if (solver.rank() < 3)
        return std::nullopt;
    const Eigen::Vector3d d = solver.solve(squares);
    const double cx = -0.5 * d(0), cy = -0.5 * d(1);
    return Turn{cx, cy, std::sqrt(std::max(0.0, cx * cx + cy * cy - d(2)))};
}

double SetpointStream::turnRadiusM() const {
    const std::optional<Turn> t = turn();
    return t ? t->radiusM : std::numeric_limits<double>::infinity();
}

double SetpointStream::straightness() const {
    return std::clamp((turnRadiusM() - kTurningRadiusM) / (kStraightRadiusM - kTurningRadiusM), 0.0,
                      1.0);
}

Setpoint SetpointStream::at(double timeS) const {
    if (points_.empty())
        return {};
    const Noted& last = points_.back();
    if (points_.size() < 4)
        return {last.point.xM, last.point.yM};
    const int n = static_cast<int>(points_.size());
    const Steady steady = this->steady();
    auto steadyTimeS = [&](int i) { return steady.firstS + steady.gapS * i; };
    const double meanTimeS = 0.5 * (steady.firstS + steady.lastS);
    // A turn of steady speed and radius through the points (a line when they barely bend): its
    // velocity and acceleration are the path's, where a polynomial's lag behind on a curve.
    Setpoint s;
    double meanX = 0.0, meanY = 0.0;
    for (const Noted& p : points_) {
        meanX += p.point.xM / n;
        meanY += p.point.yM / n;
    }
    const std::optional<Turn> fitted = turn();
    if (fitted && fitted->radiusM < kStraightRadiusM) {
        const double cx = fitted->centreX, cy = fitted->centreY, radiusM = fitted->radiusM;
        // The angle round the centre against time: unwrapped, then a line through them.
        std::vector<double> angles(n);
        for (int i = 0; i < n; ++i) {
            angles[i] =
                std::atan2(points_[i].point.yM - meanY - cy, points_[i].point.xM - meanX - cx);
            if (i > 0)
                angles[i] = angles[i - 1] + std::remainder(angles[i] - angles[i - 1], 2 * kPi);
        }
        double meanAngle = 0.0;
        for (double a : angles)
            meanAngle += a / n;
        double cov = 0.0, var = 0.0;
        for (int i = 0; i < n; ++i) {
            const double t = steadyTimeS(i) - meanTimeS;
            cov += t * (angles[i] - meanAngle);
            var += t * t;
        }
        const double rate = cov / var;
        const double angle = meanAngle + rate * (timeS - meanTimeS);
        const double c = std::cos(angle), sn = std::sin(angle);
        s.xM = meanX + cx + radiusM * c;
        s.yM = meanY + cy + radiusM * sn;
        s.vxMps = -radiusM * rate * sn;
        s.vyMps = radiusM * rate * c;
        s.axMps2 = -radiusM * rate * rate * c;
        s.ayMps2 = -radiusM * rate * rate * sn;
        return s;
    }
    // Straight: a line in time through the points.
    double covX = 0.0, covY = 0.0, var = 0.0;
    for (int i = 0; i < n; ++i) {
        const double t = steadyTimeS(i) - meanTimeS;
        covX += t * (points_[i].point.xM - meanX);
        covY += t * (points_[i].point.yM - meanY);
        var += t * t;
    }
    s.vxMps = covX / var;
    s.vyMps = covY / var;
    s.xM = meanX + s.vxMps * (timeS - meanTimeS);
    s.yM = meanY + s.vyMps * (timeS - meanTimeS);
    return s;
}

}  // namespace ballplate::control
