#pragma once

#include <optional>
#include <string>
#include <vector>

#include "ballplate/kinematics/plate_pose.hpp"
#include "ballplate/pipeline/loop_snapshot.hpp"
#include "ballplate/vision/level_reference.hpp"

namespace ballplate::pipeline {

/// The plate's level as the camera sees it: the reference in use, and a capture of a new one
/// from the poses of a plate held still where it is commanded level.
class LevelCapture {
  public:
    /// The level reference in use, if any.
    const std::optional<vision::LevelReference>& reference() const { return reference_; }
    /// Uses `level` (none: the tilt cannot be measured) and drops a capture under way, which
    /// saw another camera.
    void use(const std::optional<vision::LevelReference>& level);

    /// Takes `plate` as level for `frames` 1, else starts averaging the next `frames`
    /// whole-board poses while the command stays `sentTilt`. Throws std::runtime_error when
    /// `plate` is missing or from the markers alone. A plate whose `commandTilt` is not level
    /// is not taken: problem() then names the tilt. Returns true when the reference changed.
    bool start(const vision::PlateObservation& plate, const kinematics::Tilt& commandTilt,
               const kinematics::Tilt& sentTilt, int frames);
    /// Adds this frame's `plate` to a capture under way (dropping it if the plate was moved
    /// or balanced) and writes the capture's state into `snapshot`. Returns true when the
    /// reference changed.
    bool observe(const vision::PlateObservation& plate, const kinematics::Tilt& sentTilt,
                 LoopMode mode, LoopSnapshot* snapshot);

    /// The median fit of the last multi-frame capture's poses: the camera's corner noise on a
    /// still plate (none until one is taken).
    std::optional<double> stillFitPx() const { return stillFitPx_; }

  private:
    void drop(std::string why);
    std::optional<double> stillFitPx_;

    std::optional<vision::LevelReference> reference_;
    std::vector<vision::PlateObservation> poses_;  // of a capture under way
    int wanted_ = 0;                               // 0: none under way
    kinematics::Tilt heldTilt_;
    std::string problem_;
};

}  // namespace ballplate::pipeline
