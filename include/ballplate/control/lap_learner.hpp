#pragma once

#include <vector>

#include "ballplate/control/setpoint.hpp"

namespace ballplate::control {

/// Lap-by-lap learning for a path that repeats (iterative learning control): the error seen at
/// each point of one lap moves what the loops aim at there on the next, so an error that comes
/// back every lap is taken out. What a lap teaches is smoothed along the lap and bounded, so
/// camera noise and what does not repeat are not learnt.
class LapLearner {
  public:
    struct Settings {
        int bins = 200;  ///< points per lap the correction is kept at
        /// Share of a lap's error taken into the next: 0.3 learns an 8 cm circle in 4 s to 0.53
        /// mm RMS in four laps on the default twin; 0.5 to 0.58, 0.8 to 0.69 (more noise kept).
        double gain = 0.3;
        double leadS = 0.1;  ///< an aim moved now shows in the error this much later
        /// Half-width of the smoothing along the lap, as a share of it. It keeps out what the
        /// loop cannot follow: at 3 % a 20 fps, 115 ms rig with 1.7° of play learnt its way into
        /// a ±10° oscillation and dropped the ball after 17-19 laps of the 8 cm circle in 4 s;
        /// at 6 % it holds 1.4 mm, and the default twin is no worse (0.57 mm).
        double smoothShare = 0.06;
        double mostM = 0.01;  ///< the correction never moves the aim further than this
    };

    /// A learner for a lap of `periodS` (throws std::invalid_argument for a lap that is not
    /// positive or settings that mean nothing).
    explicit LapLearner(double periodS, const Settings& settings);
    explicit LapLearner(double periodS) : LapLearner(periodS, Settings{}) {}

    /// Notes the error (the path minus the ball) seen `tS` into the path. The first lap is
    /// only watched (it holds the path's start); each later lap, once over, is learnt from if
    /// most of it was seen.
    void observe(double tS, double errorXM, double errorYM);
    /// The same for the ball as seen (nothing when unseen) against the path's setpoint there.
    void observe(double tS, const Setpoint& path, const BallMeasurement& ball);
    /// The correction to add to the path's setpoint `tS` into the path (its velocity too).
    Setpoint correctionAt(double tS) const;
    /// What the loops aim at: the path's setpoint `tS` into the path plus the correction there
    /// (the path itself before it starts).
    Setpoint aimAt(const Setpoint& path, double tS) const;
    /// Laps learnt from so far.
    int lapsLearnt() const { return lapsLearnt_; }
    /// Forgets what was learnt (a new path).
    void reset();

  private:
    struct Bin {
        double xM = 0.0;
        double yM = 0.0;
    };
    int binOf(double tS) const;
    void learnLap();

    double periodS_;
    Settings settings_;
    std::vector<Bin> correction_;
    std::vector<Bin> errorSum_;
    std::vector<int> errorCount_;
    long lap_ = -1;
    int lapsLearnt_ = 0;
};

}  // namespace ballplate::control
