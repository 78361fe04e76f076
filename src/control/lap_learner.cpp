#include "ballplate/control/lap_learner.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ballplate::control {
namespace {

// A lap is learnt from only if this share of its points was seen (a lost ball, a pause).
constexpr double kLeastSeenShare = 0.8;
// Beyond this many laps a path's time is no count of laps (and would not fit one).
constexpr double kMostLaps = 1e12;

}  // namespace

LapLearner::LapLearner(double periodS, const Settings& settings)
    : periodS_(periodS), settings_(settings) {
    if (!(periodS > 0.0) || !std::isfinite(periodS))
        throw std::invalid_argument("a lap must take a positive time");
    if (settings.bins < 8 || settings.bins > 10000 ||
        !(settings.gain > 0.0 && settings.gain <= 1.0) ||
        !(settings.leadS >= 0.0 && settings.leadS < periodS) ||
        !(settings.smoothShare >= 0.0 && settings.smoothShare <= 0.25) ||
        !(settings.mostM > 0.0 && std::isfinite(settings.mostM)))
        throw std::invalid_argument(
            "lap learning: bins 8..10000, gain (0, 1], lead within the lap, smoothing 0..0.25 "
            "of it, a positive bound");
    reset();
}

void LapLearner::reset() {
    correction_.assign(settings_.bins, {});
    errorSum_.assign(settings_.bins, {});
    errorCount_.assign(settings_.bins, 0);
    lap_ = -1;
    lapsLearnt_ = 0;
}

int LapLearner::binOf(double tS) const {
    const double phase = tS / periodS_ - std::floor(tS / periodS_);
    return std::clamp(static_cast<int>(phase * settings_.bins), 0, settings_.bins - 1);
}

void LapLearner::observe(double tS, double errorXM, double errorYM) {
    if (!std::isfinite(errorXM) || !std::isfinite(errorYM) || !(tS >= 0.0) ||
        !(tS / periodS_ < kMostLaps))
        return;
    const long lap = static_cast<long>(std::floor(tS / periodS_));
    if (lap != lap_) {
        if (lap == lap_ + 1 && lap_ >= 1)
            learnLap();
        errorSum_.assign(settings_.bins, {});
        errorCount_.assign(settings_.bins, 0);
        lap_ = lap;
    }
    const int k = binOf(tS);
    errorSum_[k].xM += errorXM;
    errorSum_[k].yM += errorYM;
    ++errorCount_[k];
}

void LapLearner::observe(double tS, const Setpoint& path, const BallMeasurement& ball) {
    if (ball.seen)
        observe(tS, path.xM - ball.xM, path.yM - ball.yM);
}

void LapLearner::learnLap() {
    const int n = settings_.bins;
    // Bins no frame fell in (a camera slower than the bins) take their nearest seen
    // neighbours' mean; a lap mostly unseen teaches nothing.
    std::vector<Bin> error(n);
    std::vector<bool> seen(n, false);
    for (int k = 0; k < n; ++k) {
        if (errorCount_[k] > 0) {
            error[k] = {errorSum_[k].xM / errorCount_[k], errorSum_[k].yM / errorCount_[k]};
            seen[k] = true;
        }
    }
    // Smoothing over a window wider than the gaps fills them; the share of the lap seen is
    // judged on that window.
    const int half = std::max(1, static_cast<int>(std::lround(settings_.smoothShare * n)));
    const int lead = static_cast<int>(std::lround(settings_.leadS / periodS_ * n));
    std::vector<Bin> step(n);
    int covered = 0;
    for (int k = 0; k < n; ++k) {
        double sx = 0.0, sy = 0.0;
        int count = 0;
        for (int d = -half; d <= half; ++d) {
            const int j = ((k + lead + d) % n + n) % n;
            if (seen[j]) {
                sx += error[j].xM;
                sy += error[j].yM;
                ++count;
            }
        }
        if (count > 0) {
            step[k] = {sx / count, sy / count};
            ++covered;
        }
    }
    if (covered < kLeastSeenShare * n)
        return;
    for (int k = 0; k < n; ++k) {
        Bin& c = correction_[k];
        c.xM += settings_.gain * step[k].xM;
        c.yM += settings_.gain * step[k].yM;
        const double size = std::hypot(c.xM, c.yM);
        if (size > settings_.mostM) {
            c.xM *= settings_.mostM / size;
            c.yM *= settings_.mostM / size;
        }
    }
    ++lapsLearnt_;
}

Setpoint LapLearner::correctionAt(double tS) const {
    Setpoint c;
    if (lapsLearnt_ == 0 || !std::isfinite(tS))
        return c;
    const int n = settings_.bins;
    const double position = (tS / periodS_ - std::floor(tS / periodS_)) * n;
    const int k = std::clamp(static_cast<int>(position), 0, n - 1);
    const int next = (k + 1) % n;
    const double f = position - k;
    c.xM = (1.0 - f) * correction_[k].xM + f * correction_[next].xM;
    c.yM = (1.0 - f) * correction_[k].yM + f * correction_[next].yM;
    const double binS = periodS_ / n;
    c.vxMps = (correction_[next].xM - correction_[k].xM) / binS;
    c.vyMps = (correction_[next].yM - correction_[k].yM) / binS;
    return c;
}

Setpoint LapLearner::aimAt(const Setpoint& path, double tS) const {
    Setpoint aim = path;
    if (!(tS >= 0.0))
        return aim;
    const Setpoint c = correctionAt(tS);
    aim.xM += c.xM;
    aim.yM += c.yM;
    aim.vxMps += c.vxMps;
    aim.vyMps += c.vyMps;
    return aim;
}

}  // namespace ballplate::control
