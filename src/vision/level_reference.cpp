#include "ballplate/vision/level_reference.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/persistence.hpp>
#include <stdexcept>

#include "ballplate/common/event_log.hpp"
#include "ballplate/common/units.hpp"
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
    return average({levelPlate});
}

LevelReference LevelReference::average(const std::vector<PlateObservation>& levelPlates) {
    if (levelPlates.empty())
        throw std::invalid_argument("no poses to average into a level reference");
    // The rotation nearest the mean of the rotations (their sum projected back onto SO(3)).
    cv::Matx33d sum = cv::Matx33d::zeros();
    for (const PlateObservation& p : levelPlates)
        sum += rotationOf(p);
    cv::Mat w, u, vt;
    cv::SVD::compute(cv::Mat(sum), w, u, vt);
    cv::Matx33d mean(cv::Mat(u * vt));
    if (cv::determinant(mean) < 0) {
        const cv::Matx33d flip(1, 0, 0, 0, 1, 0, 0, 0, -1);
        mean = cv::Matx33d(u) * flip * cv::Matx33d(vt);
    }
    LevelReference reference;
    reference.boardToCamera = mean;
    reference.date = detail::todayIso();
    reference.frames = static_cast<int>(levelPlates.size());
    const cv::Vec3d meanNormal = mean * cv::Vec3d(0, 0, -1);
    double squares = 0.0;
    for (const PlateObservation& p : levelPlates) {
        const cv::Vec3d n = rotationOf(p) * cv::Vec3d(0, 0, -1);
        const double angle = std::acos(std::clamp(n.dot(meanNormal), -1.0, 1.0));
        squares += angle * angle;
    }
    reference.spreadDeg = radToDeg(std::sqrt(squares / static_cast<double>(levelPlates.size())));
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
    for (int i = 0; i < 9; ++i) {
        if (!std::isfinite(boardToCamera.val[i]))
            return "holds a value that is not a finite number";
    }
    const cv::Matx33d shouldBeIdentity = boardToCamera.t() * boardToCamera;
    if (cv::norm(shouldBeIdentity - cv::Matx33d::eye()) > 1e-6 ||
        cv::determinant(boardToCamera) < 0)
        return "not a rotation";
    return {};
}

void saveLevelReference(const std::string& path, const LevelReference& reference) {
    cv::FileStorage fs(
        ".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    fs << "board_to_camera" << cv::Mat(reference.boardToCamera) << "date" << reference.date
       << "frames" << reference.frames << "spread_deg" << reference.spreadDeg;
    config::writeFileAtomically(path, fs.releaseAndGetString());
    common::logEvent(common::LogLevel::Info, "vision",
                     "level reference saved to " + path + " (" + std::to_string(reference.frames) +
                         " frames, spread " + std::to_string(reference.spreadDeg) + " deg)");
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
    if (!fs["frames"].empty())
        reference.frames = static_cast<int>(fs["frames"]);
    if (!fs["spread_deg"].empty())
        reference.spreadDeg = static_cast<double>(fs["spread_deg"]);
    if (reference.frames < 1 || !(reference.spreadDeg >= 0.0) ||
        !std::isfinite(reference.spreadDeg))
        throw config::ConfigError(path +
                                  ": frames and spread_deg: at least 1 frame, a spread "
                                  "not below 0");
    return reference;
}

}  // namespace ballplate::vision
