#include "ballplate/vision/level_reference.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/persistence.hpp>

#include "ballplate/config/json_fields.hpp"
#include "file_helpers.hpp"

namespace ballplate::vision {
namespace {

// Board axes (x right, y down on the print, z into it) → plate axes (x right, y up, z out).
const cv::Matx33d kBoardToPlate(1, 0, 0, 0, -1, 0, 0, 0, -1);

cv::Matx33d rotationOf(const PlateObservation& o) {
    cv::Matx33d r;
    cv::Rodrigues(o.rvec, r);
    return r;
}

}  // namespace

LevelReference LevelReference::capture(const PlateObservation& levelPlate) {
    LevelReference reference;
    reference.boardToCamera = rotationOf(levelPlate);
    reference.date = detail::todayIso();
    return reference;
}

kinematics::Tilt LevelReference::tiltOf(const PlateObservation& plate) const {
    // The plate's normal, in the level plate's own frame.
    const cv::Vec3d normalBoard = boardToCamera.t() * (rotationOf(plate) * cv::Vec3d(0, 0, -1));
    const cv::Vec3d normalPlate = kBoardToPlate * normalBoard;
    return kinematics::tiltFromNormal({normalPlate[0], normalPlate[1], normalPlate[2]});
}

std::string LevelReference::validate() const {
    // A rotation: orthonormal, determinant +1, or the values were edited by hand.
    const cv::Matx33d shouldBeIdentity = boardToCamera.t() * boardToCamera;
    if (cv::norm(shouldBeIdentity - cv::Matx33d::eye()) > 1e-6 ||
        cv::determinant(boardToCamera) < 0)
        return "not a rotation";
    return {};
}

void saveLevelReference(const std::string& path, const LevelReference& reference) {
    cv::FileStorage fs(
        ".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    fs << "board_to_camera" << cv::Mat(reference.boardToCamera) << "date" << reference.date;
    config::writeFileAtomically(path, fs.releaseAndGetString());
}

LevelReference loadLevelReference(const std::string& path) {
    cv::FileStorage fs = detail::openYamlForReading(path);
    cv::Mat r;
    if (fs["board_to_camera"].empty())
        throw config::ConfigError(path + ": board_to_camera: missing");
    fs["board_to_camera"] >> r;
    if (r.rows != 3 || r.cols != 3)
        throw config::ConfigError(path + ": board_to_camera: needs 3x3 values");
    r.convertTo(r, CV_64F);
    LevelReference reference;
    reference.boardToCamera = cv::Matx33d(r);
    if (const std::string problem = reference.validate(); !problem.empty())
        throw config::ConfigError(path + ": board_to_camera: " + problem);
    if (!fs["date"].empty())
        reference.date = static_cast<std::string>(fs["date"]);
    return reference;
}

}  // namespace ballplate::vision
