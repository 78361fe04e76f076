#include "ballplate/pipeline/settings_json.hpp"

#include <cmath>

#include "ballplate/common/units.hpp"

namespace ballplate::pipeline {
namespace {

nlohmann::json axisJson(const control::PidGains& g) {
    return {{"kp_deg_per_cm", g.kpDegPerCm()},
            {"ki_deg_per_cm_s", g.kiDegPerCmS()},
            {"kd_deg_s_per_cm", g.kdDegSPerCm()}};
}

control::PidGains axisFrom(const config::JsonFields& f, double filterS) {
    const auto g =
        control::PidGains::fromOperatorUnits(f.number("kp_deg_per_cm"), f.number("ki_deg_per_cm_s"),
                                             f.number("kd_deg_s_per_cm"), filterS);
    f.rejectUnknownKeys();
    return g;
}

}  // namespace

nlohmann::json gainsJson(const control::ControllerGains& gains) {
    const auto& e = gains.estimator;
    nlohmann::json json = {
        {"x", axisJson(gains.x)},
        {"y", axisJson(gains.y)},
        {"derivative_filter_s", gains.x.derivativeFilterS},
        {"estimator",
         {{"actuation_delay_s", e.actuationDelayS},
          {"acceleration_noise_mps2", e.accelerationNoiseMps2},
          {"bias_drift_mps2_per_root_s", e.biasDriftMps2PerRootS},
          {"held_bias_drift_share", e.heldBiasDriftShare}}},
        {"move_tilt_per_loop_delay_deg", radToDeg(gains.moveTiltPerLoopDelayRad)},
        {"move_tilt_share_pct", 100.0 * gains.moveTiltShare}};
    if (gains.tiltRateLimitRadPerS)
        json["tilt_rate_limit_deg_per_s"] = radToDeg(*gains.tiltRateLimitRadPerS);
    return json;
}

control::ControllerGains gainsFrom(const config::JsonFields& g) {
    control::ControllerGains gains = control::defaultControllerGains();
    const double filterS = g.number("derivative_filter_s");
    gains.x = axisFrom(g.object("x"), filterS);
    gains.y = axisFrom(g.object("y"), filterS);
    if (g.has("estimator")) {
        const auto e = g.object("estimator");
        auto& t = gains.estimator;
        t.actuationDelayS = e.numberOr("actuation_delay_s", t.actuationDelayS);
        t.accelerationNoiseMps2 = e.numberOr("acceleration_noise_mps2", t.accelerationNoiseMps2);
        t.biasDriftMps2PerRootS = e.numberOr("bias_drift_mps2_per_root_s", t.biasDriftMps2PerRootS);
        t.heldBiasDriftShare = e.numberOr("held_bias_drift_share", t.heldBiasDriftShare);
        if (auto problem = t.validate(); !problem.empty())
            e.fail("", problem);
        e.rejectUnknownKeys();
    }
    gains.moveTiltPerLoopDelayRad = degToRad(
        g.numberOr("move_tilt_per_loop_delay_deg", radToDeg(gains.moveTiltPerLoopDelayRad)));
    gains.moveTiltShare = 0.01 * g.numberOr("move_tilt_share_pct", 100.0 * gains.moveTiltShare);
    if (g.has("tilt_rate_limit_deg_per_s"))
        gains.tiltRateLimitRadPerS = degToRad(g.number("tilt_rate_limit_deg_per_s"));
    g.rejectUnknownKeys();
    if (const std::string problem = gains.validate(); !problem.empty())
        g.fail("", problem);
    return gains;
}

nlohmann::json levelReferenceJson(const vision::LevelReference& level) {
    std::vector<double> rotation(level.boardToCamera.val, level.boardToCamera.val + 9);
    return {{"board_to_camera", rotation}, {"date", level.date}};
}

vision::LevelReference levelReferenceFrom(const config::JsonFields& l) {
    const auto rotation = l.numbers("board_to_camera");
    if (rotation.size() != 9)
        l.fail("board_to_camera", "needs 9 values (a 3x3 rotation, row by row)");
    vision::LevelReference level;
    for (int i = 0; i < 9; ++i)
        level.boardToCamera.val[i] = rotation[i];
    if (const std::string problem = level.validate(); !problem.empty())
        l.fail("board_to_camera", problem);
    level.date = l.textOr("date", "");
    l.rejectUnknownKeys();
    return level;
}

nlohmann::json calibrationJson(const vision::CameraCalibration& c) {
    return {{"camera_matrix", std::vector<double>(c.cameraMatrix.val, c.cameraMatrix.val + 9)},
            {"distortion", c.distortion},
            {"image_width", c.imageSize.width},
            {"image_height", c.imageSize.height},
            {"reprojection_error_px",
             c.reprojectionErrorPx ? nlohmann::json(*c.reprojectionErrorPx) : nlohmann::json()},
            {"board", c.board},
            {"date", c.date},
            {"file", c.file}};
}

vision::CameraCalibration calibrationFrom(const config::JsonFields& f) {
    vision::CameraCalibration c;
    const auto matrix = f.numbers("camera_matrix");
    if (matrix.size() != 9)
        f.fail("camera_matrix", "needs 9 values (a 3x3 matrix, row by row)");
    for (int i = 0; i < 9; ++i)
        c.cameraMatrix.val[i] = matrix[i];
    const cv::Matx33d& k = c.cameraMatrix;
    // A pinhole matrix: focal lengths of a pixel to a million, the centre within 16384 px, no
    // skew, last row 0 0 1.
    auto within = [](double v, double low, double high) { return v >= low && v <= high; };
    if (!within(k(0, 0), 1.0, 1e6) || !within(k(1, 1), 1.0, 1e6) ||
        !within(k(0, 2), -16384.0, 16384.0) || !within(k(1, 2), -16384.0, 16384.0) ||
        k(0, 1) != 0.0 || k(1, 0) != 0.0 || k(2, 0) != 0.0 || k(2, 1) != 0.0 || k(2, 2) != 1.0)
        f.fail("camera_matrix",
               "needs focal lengths of 1..1e6 px, a centre within ±16384 px, no skew and a last "
               "row 0 0 1");
    c.distortion = f.numbers("distortion");
    const std::size_t n = c.distortion.size();
    if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
        f.fail("distortion", "needs 4, 5, 8, 12 or 14 values (OpenCV's models)");
    for (double d : c.distortion) {
        if (!within(d, -1000.0, 1000.0))
            f.fail("distortion", "each coefficient must lie within ±1000");
    }
    c.imageSize = {f.integerIn("image_width", 16, 16384), f.integerIn("image_height", 16, 16384)};
    if (f.has("reprojection_error_px") && !f.raw().at("reprojection_error_px").is_null())
        c.reprojectionErrorPx = f.numberIn("reprojection_error_px", 0.0, 100.0, "px");
    c.board = f.textOr("board", "");
    c.date = f.textOr("date", "");
    c.file = f.textOr("file", "");
    f.rejectUnknownKeys();
    return c;
}

}  // namespace ballplate::pipeline
