#include "ballplate/vision/camera_calibration.hpp"

#include <cmath>
#include <opencv2/core/persistence.hpp>

#include "ballplate/common/event_log.hpp"
#include "ballplate/config/json_fields.hpp"
#include "file_helpers.hpp"

namespace ballplate::vision {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& key,
                       const std::string& problem) {
    throw config::ConfigError(path + ": " + key + ": " + problem);
}

// The matrix under `key`, of any shape; refused when missing or not a matrix.
cv::Mat readAnyMatrix(const cv::FileStorage& fs, const std::string& path, const std::string& key) {
    const cv::FileNode node = fs[key];
    if (node.empty())
        fail(path, key, "missing");
    cv::Mat m;
    try {
        node >> m;
    } catch (const cv::Exception&) {
        fail(path, key, "not a matrix");
    }
    if (m.empty())
        fail(path, key, "not a matrix");
    return m;
}

cv::Mat readMatrix(const cv::FileStorage& fs, const std::string& path, const std::string& key,
                   int rows, int cols) {
    cv::Mat m = readAnyMatrix(fs, path, key);
    if (m.total() != static_cast<std::size_t>(rows * cols)) {
        fail(path, key, "needs " + std::to_string(rows) + "x" + std::to_string(cols) + " values");
    }
    m.convertTo(m, CV_64F);
    m = m.reshape(1, rows);
    for (double v : cv::Mat_<double>(m)) {
        if (!std::isfinite(v))
            fail(path, key, "has a value that is not finite");
    }
    return m;
}

// The distortion in any of the lengths OpenCV's models use, as a row or a column.
std::vector<double> readDistortion(const cv::FileStorage& fs, const std::string& path) {
    const std::string key = "distortion_coefficients";
    cv::Mat m = readAnyMatrix(fs, path, key);
    const std::size_t n = m.total();
    if ((m.rows != 1 && m.cols != 1) || (n != 4 && n != 5 && n != 8 && n != 12 && n != 14))
        fail(path, key,
             "needs 4, 5, 8, 12 or 14 values in a row (OpenCV's models), not " +
                 std::to_string(m.rows) + "x" + std::to_string(m.cols));
    m.convertTo(m, CV_64F);
    std::vector<double> values(m.begin<double>(), m.end<double>());
    for (double v : values) {
        if (!std::isfinite(v) || std::abs(v) > 1000.0)
            fail(path, key, "each coefficient must be finite and within ±1000");
    }
    return values;
}

int readPositiveInt(const cv::FileStorage& fs, const std::string& path, const std::string& key) {
    const cv::FileNode node = fs[key];
    if (node.empty())
        fail(path, key, "missing");
    if (!node.isInt())
        fail(path, key, "must be a whole number");
    const int value = static_cast<int>(node);
    if (value <= 0)
        fail(path, key, "must be positive");
    return value;
}

void checkIntrinsics(const CameraCalibration& c, const std::string& path, const std::string& key) {
    const auto& k = c.cameraMatrix;
    if (!(k(0, 0) > 0 && k(1, 1) > 0))
        fail(path, key, "focal lengths must be positive");
    if (k(0, 2) <= 0 || k(1, 2) <= 0 || k(0, 2) >= c.imageSize.width ||
        k(1, 2) >= c.imageSize.height) {
        fail(path, key, "principal point lies outside the image");
    }
}

}  // namespace

CameraCalibration CameraCalibration::scaledTo(const cv::Size& size) const {
    if (size == imageSize)
        return *this;
    // Same aspect ratio, to within a pixel's rounding.
    const double aspect = static_cast<double>(imageSize.width) / imageSize.height;
    const double wanted = static_cast<double>(size.width) / size.height;
    if (size.width <= 0 || size.height <= 0 || std::abs(aspect - wanted) > 1.0 / size.height) {
        throw config::ConfigError((file.empty() ? std::string("a calibration") : file) +
                                  ": made at " + std::to_string(imageSize.width) + "x" +
                                  std::to_string(imageSize.height) + " cannot serve " +
                                  std::to_string(size.width) + "x" + std::to_string(size.height) +
                                  ": another aspect ratio is a crop, calibrate again");
    }
    const double sx = static_cast<double>(size.width) / imageSize.width;
    const double sy = static_cast<double>(size.height) / imageSize.height;
    CameraCalibration scaled = *this;
    // Pixel centres: x' + 0.5 = s·(x + 0.5), so the principal point moves by half a pixel too.
    scaled.cameraMatrix(0, 0) *= sx;
    scaled.cameraMatrix(1, 1) *= sy;
    scaled.cameraMatrix(0, 2) = sx * (cameraMatrix(0, 2) + 0.5) - 0.5;
    scaled.cameraMatrix(1, 2) = sy * (cameraMatrix(1, 2) + 0.5) - 0.5;
    scaled.imageSize = size;
    if (reprojectionErrorPx)
        scaled.reprojectionErrorPx = *reprojectionErrorPx * std::sqrt(sx * sy);
    return scaled;
}

CameraCalibration loadCameraCalibration(const std::string& path) {
    cv::FileStorage fs = detail::openYamlForReading(path);
    CameraCalibration c;
    c.imageSize = {readPositiveInt(fs, path, "image_width"),
                   readPositiveInt(fs, path, "image_height")};
    c.cameraMatrix = cv::Matx33d(readMatrix(fs, path, "camera_matrix", 3, 3));
    c.distortion = readDistortion(fs, path);
    checkIntrinsics(c, path, "camera_matrix");
    // Other tools' files often leave the residual out: then it is not known.
    const cv::FileNode rms = fs["avg_reprojection_error"];
    if (!rms.empty()) {
        if (!rms.isReal() && !rms.isInt())
            fail(path, "avg_reprojection_error", "must be a number");
        const double px = static_cast<double>(rms);
        if (!(px >= 0 && px <= 100))
            fail(path, "avg_reprojection_error", "must be within 0..100 px");
        c.reprojectionErrorPx = px;
    }
    if (!fs["board"].empty())
        c.board = static_cast<std::string>(fs["board"]);
    if (!fs["date"].empty())
        c.date = static_cast<std::string>(fs["date"]);
    c.file = path;
    return c;
}

void saveCameraCalibration(const std::string& path, const CameraCalibration& c) {
    cv::FileStorage fs(
        ".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    fs << "image_width" << c.imageSize.width << "image_height" << c.imageSize.height;
    fs << "camera_matrix" << cv::Mat(c.cameraMatrix);
    fs << "distortion_coefficients" << cv::Mat(c.distortion).reshape(1, 1);
    if (c.reprojectionErrorPx)
        fs << "avg_reprojection_error" << *c.reprojectionErrorPx;
    fs << "board" << c.board << "date" << c.date;
    config::writeFileAtomically(path, fs.releaseAndGetString());
    common::logEvent(common::LogLevel::Info, "vision",
                     "camera calibration saved to " + path + " (" +
                         std::to_string(c.imageSize.width) + "x" +
                         std::to_string(c.imageSize.height) + ", RMS " +
                         (c.reprojectionErrorPx ? std::to_string(*c.reprojectionErrorPx)
                                                : std::string("not known")) +
                         " px)");
}

CameraCalibration importLegacyJsonCalibration(const std::string& path, const cv::Size& imageSize) {
    const nlohmann::json json = config::readJsonFile(path);
    const config::JsonFields root(json, path);
    CameraCalibration c;
    c.imageSize = imageSize;
    c.reprojectionErrorPx = root.numberIn("ret", 0.0, 100.0, "px");
    if (!root.has("mtx"))
        root.fail("mtx", "missing");
    if (!root.has("dist"))
        root.fail("dist", "missing");
    const auto& mtx = root.raw().at("mtx");
    if (!mtx.is_array() || mtx.size() != 3)
        root.fail("mtx", "needs 3 rows of 3 numbers");
    for (int r = 0; r < 3; ++r) {
        if (!mtx[r].is_array() || mtx[r].size() != 3)
            root.fail("mtx", "needs 3 rows of 3 numbers");
        for (int k = 0; k < 3; ++k) {
            if (!mtx[r][k].is_number())
                root.fail("mtx", "needs 3 rows of 3 numbers");
            c.cameraMatrix(r, k) = mtx[r][k].get<double>();
        }
    }
    // The old program wrote dist as [[k1, k2, p1, p2, k3]].
    const auto& dist = root.raw().at("dist");
    const auto& row = dist.is_array() && dist.size() == 1 && dist[0].is_array() ? dist[0] : dist;
    if (!row.is_array() || row.size() != 5)
        root.fail("dist", "needs 5 numbers (k1 k2 p1 p2 k3)");
    for (int i = 0; i < 5; ++i) {
        if (!row[i].is_number())
            root.fail("dist", "needs 5 numbers (k1 k2 p1 p2 k3)");
        c.distortion[i] = row[i].get<double>();
    }
    checkIntrinsics(c, path, "mtx");
    c.board = "imported from the old program";
    return c;
}

}  // namespace ballplate::vision
