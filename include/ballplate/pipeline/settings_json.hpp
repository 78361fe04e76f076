#pragma once

#include <nlohmann/json.hpp>

#include "ballplate/config/json_fields.hpp"
#include "ballplate/control/pid_gains.hpp"
#include "ballplate/vision/camera_calibration.hpp"
#include "ballplate/vision/level_reference.hpp"

namespace ballplate::pipeline {

/// The controller's gains and estimator settings as JSON, in operator units (deg per cm).
nlohmann::json gainsJson(const control::ControllerGains& gains);
/// Reads what gainsJson writes; throws config::ConfigError naming the field. An "estimator"
/// left out keeps the estimator's defaults.
control::ControllerGains gainsFrom(const config::JsonFields& fields);

/// A level reference as JSON: {"board_to_camera": [9, row by row], "date"}.
nlohmann::json levelReferenceJson(const vision::LevelReference& level);
/// Reads what levelReferenceJson writes; throws config::ConfigError naming the field.
vision::LevelReference levelReferenceFrom(const config::JsonFields& fields);

/// A camera calibration as JSON (matrix row by row, distortion, size, residual, file, date).
nlohmann::json calibrationJson(const vision::CameraCalibration& camera);
/// Reads what calibrationJson writes; throws config::ConfigError naming the field.
vision::CameraCalibration calibrationFrom(const config::JsonFields& fields);

}  // namespace ballplate::pipeline
