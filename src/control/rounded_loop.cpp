#include "ballplate/control/rounded_loop.hpp"

#include <algorithm>
#include <cmath>

namespace ballplate::control {

RoundedLoop::RoundedLoop(const std::vector<PathPoint>& input, double cornerRadiusM) {
    std::vector<PathPoint> corners;
    for (const auto& p : input) {
        if (corners.empty() ||
            std::hypot(p.xM - corners.back().xM, p.yM - corners.back().yM) > 1e-9)
            corners.push_back(p);
    }
    while (corners.size() > 1 && std::hypot(corners.front().xM - corners.back().xM,
                                            corners.front().yM - corners.back().yM) <= 1e-9)
        corners.pop_back();
    const std::size_t n = corners.size();
    if (n < 2) {
        if (n == 1)
            pieces_.push_back({false, corners.front(), 1.0, 0.0, 0, 0, 0, 0.0});
        return;
    }
    auto side = [&](std::size_t i) {  // from corner i to corner i + 1
        const PathPoint& a = corners[i % n];
        const PathPoint& b = corners[(i + 1) % n];
        return std::hypot(b.xM - a.xM, b.yM - a.yM);
    };
    // Per corner: where its arc starts and ends along the sides (the tangent length).
    struct Corner {
        double tangentM = 0, radiusM = 0, startAngle = 0, turn = 0, sweep = 0;
        PathPoint centre, in, out;
    };
    std::vector<Corner> arcs(n);
    for (std::size_t i = 0; i < n; ++i) {
        const PathPoint& prev = corners[(i + n - 1) % n];
        const PathPoint& at = corners[i];
        const PathPoint& next = corners[(i + 1) % n];
        const double inLen = side(i + n - 1), outLen = side(i);
        const double ix = (at.xM - prev.xM) / inLen, iy = (at.yM - prev.yM) / inLen;
        const double ox = (next.xM - at.xM) / outLen, oy = (next.yM - at.yM) / outLen;
        const double cross = ix * oy - iy * ox;
        const double sweep = std::atan2(cross, ix * ox + iy * oy);  // signed turn
        Corner& c = arcs[i];
        c.in = c.out = at;
        if (std::abs(sweep) < 1e-6 || cornerRadiusM <= 0.0)
            continue;
        // Half of each side at most, so neighbouring arcs never overlap.
        c.tangentM =
            std::min({cornerRadiusM * std::tan(std::abs(sweep) / 2), 0.5 * inLen, 0.5 * outLen});
        c.radiusM = c.tangentM / std::tan(std::abs(sweep) / 2);
        c.turn = sweep > 0 ? 1.0 : -1.0;
        c.sweep = std::abs(sweep);
        c.in = {at.xM - ix * c.tangentM, at.yM - iy * c.tangentM};
        c.out = {at.xM + ox * c.tangentM, at.yM + oy * c.tangentM};
        // The centre lies to the inside of the turn, one radius from where the arc starts.
        c.centre = {c.in.xM - c.turn * iy * c.radiusM, c.in.yM + c.turn * ix * c.radiusM};
        c.startAngle = std::atan2(c.in.yM - c.centre.yM, c.in.xM - c.centre.xM);
    }
    for (std::size_t i = 0; i < n; ++i) {
        const Corner& here = arcs[i];
        const Corner& next = arcs[(i + 1) % n];
        if (here.radiusM > 0.0) {
            pieces_.push_back({true, here.centre, 0, 0, here.radiusM, here.startAngle, here.turn,
                               here.radiusM * here.sweep});
        }
        const double dx = next.in.xM - here.out.xM, dy = next.in.yM - here.out.yM;
        const double length = std::hypot(dx, dy);
        if (length > 0.0)
            pieces_.push_back({false, here.out, dx / length, dy / length, 0, 0, 0, length});
    }
    for (const auto& p : pieces_)
        lengthM_ += p.lengthM;
}

Setpoint RoundedLoop::at(double alongM, double speedMps) const {
    if (pieces_.empty())
        return {};
    if (lengthM_ <= 0.0 || !std::isfinite(alongM))
        return {pieces_.front().start.xM, pieces_.front().start.yM};
    double s = std::fmod(std::fmod(alongM, lengthM_) + lengthM_, lengthM_);
    for (const auto& p : pieces_) {
        if (s > p.lengthM && &p != &pieces_.back()) {
            s -= p.lengthM;
            continue;
        }
        s = std::min(s, p.lengthM);
        if (!p.arc) {
            return {p.start.xM + p.dirX * s,
                    p.start.yM + p.dirY * s,
                    p.dirX * speedMps,
                    p.dirY * speedMps,
                    0.0,
                    0.0};
        }
        const double phi = p.startAngle + p.turn * s / p.radiusM;
        const double c = std::cos(phi), n = std::sin(phi);
        const double centripetal = speedMps * speedMps / p.radiusM;
        return {p.start.xM + p.radiusM * c, p.start.yM + p.radiusM * n, -p.turn * n * speedMps,
                p.turn * c * speedMps,      -centripetal * c,           -centripetal * n};
    }
    return {};
}

}  // namespace ballplate::control
