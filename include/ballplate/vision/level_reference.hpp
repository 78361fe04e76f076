#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "ballplate/kinematics/plate_pose.hpp"
#include "ballplate/vision/plate_detector.hpp"

namespace ballplate::vision {

/// The plate's pose, as the camera saw it, while the rig was commanded level. Tilts measured
/// against it are the plate's own (α, β), whatever angle the camera looks from.
struct LevelReference {
    cv::Matx33d boardToCamera = cv::Matx33d::eye();
    std::string date;
    int frames = 1;          ///< poses averaged into it
    double spreadDeg = 0.0;  ///< RMS angle of their normals about the mean (0 for one pose)

    /// Captures the reference from a pose seen while the plate was level.
    static LevelReference capture(const PlateObservation& levelPlate);
    /// The mean orientation of a still, level plate seen over several frames, with the spread
    /// of those frames, so a reading says how sure it is. Throws std::invalid_argument if
    /// `levelPlates` is empty.
    static LevelReference average(const std::vector<PlateObservation>& levelPlates);
    /// The tilt (thesis convention, plate frame) of `plate` relative to this reference.
    kinematics::Tilt tiltOf(const PlateObservation& plate) const;
    /// Empty when boardToCamera is a rotation, otherwise what is wrong.
    std::string validate() const;
};

/// Writes the reference as OpenCV YAML (atomically).
void saveLevelReference(const std::string& path, const LevelReference& reference);
/// Reads it back; throws config::ConfigError naming the file and the key.
LevelReference loadLevelReference(const std::string& path);

}  // namespace ballplate::vision
