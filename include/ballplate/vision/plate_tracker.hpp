#pragma once

#include <optional>
#include <string>

#include "ballplate/vision/plate_detector.hpp"

namespace ballplate::vision {

/// When a plate pose is believable.
struct PlateTrackerSettings {
    int minCorners = 4;
    /// The share of the board's corner area a pose's points must span: four corners of one
    /// square (11 % of the shipped board's) or a row of them leave the tilt ambiguous by degrees.
    double minCoverage = 0.2;
    double maxReprojectionPx = 2.0;
    /// The most doubt a pose's tilt may carry (one standard deviation, degrees). Poses of a
    /// board small in the frame or seen by few corners can fit well and still be degrees off;
    /// on real photographs resampled to 35-50 % of their size, no pose within 0.7° of doubt
    /// was 1° off, and one in five of those above it was.
    double maxTiltSigmaDeg = 0.7;
    double maxTurnDegPerS = 300.0;  ///< MG996R servos turn the plate at about 200°/s at most
    double maxShiftMPerS = 0.5;     ///< the plate's centre barely moves at all
    /// Where the plate's centre is in the board's frame: the shift gate follows the centre,
    /// since the board's origin (a corner, 12.7 cm off) swings with every tilt.
    cv::Point3d plateCentreInBoardM{0.0, 0.0, 0.0};
    double holdS = 0.2;  ///< how long a hidden board's last pose is trusted
};

/// What the tracker makes of one frame.
struct TrackedPlate {
    enum class State { Fresh, Held, Lost };
    State state = State::Lost;
    PlateObservation pose;  ///< the pose in use (fresh, or the last good one while held)
    std::string rejected;   ///< why this frame's pose was not used (empty when fresh)
    bool usable() const { return state != State::Lost; }
};

/// Gates plate poses over time: implausible ones (too few corners, large reprojection error, a
/// jump no plate can make) are refused; a hidden or refused board keeps its last good pose for a
/// bounded time, then the plate is reported lost.
class PlateTracker {
  public:
    explicit PlateTracker(const PlateTrackerSettings& settings = {});

    /// The frame's observation, exposed at `timeS`.
    TrackedPlate update(const PlateObservation& observation, double timeS);

  private:
    std::string implausible(const PlateObservation& observation, double timeS) const;
    // Why the plate cannot have moved from the last good pose to `observation` ("" if it can).
    std::string impossibleMove(const PlateObservation& observation, double timeS) const;
    cv::Vec3d centreOf(const PlateObservation& observation) const;

    PlateTrackerSettings settings_;
    std::optional<PlateObservation> lastGood_;
    double lastGoodS_ = 0.0;
};

}  // namespace ballplate::vision
