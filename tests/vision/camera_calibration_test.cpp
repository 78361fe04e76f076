#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/calib3d.hpp>

#include "../test_paths.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/vision/camera_calibration.hpp"

namespace ballplate::vision {
namespace {

std::string rejection(const std::string& path) {
    try {
        loadCameraCalibration(path);
    } catch (const config::ConfigError& e) {
        return e.what();
    }
    return "";
}

std::string writeTemp(const std::string& name, const std::string& text) {
    const std::string path = ballplate::testing::scratchPath(name);
    std::ofstream(path) << text;
    return path;
}

TEST(CameraCalibration, ShipsTheC270ValuesFromTheSpec) {
    const CameraCalibration c = loadCameraCalibration(testing::sourcePath("calib/c270.yml"));
    EXPECT_EQ(c.imageSize, cv::Size(640, 480));
    EXPECT_DOUBLE_EQ(c.cameraMatrix(0, 0), 703.43);
    EXPECT_DOUBLE_EQ(c.cameraMatrix(1, 1), 704.04);
    EXPECT_DOUBLE_EQ(c.cameraMatrix(0, 2), 336.37);
    EXPECT_DOUBLE_EQ(c.cameraMatrix(1, 2), 236.83);
    EXPECT_DOUBLE_EQ(c.distortion[1], 0.6879);
    EXPECT_DOUBLE_EQ(c.distortion[4], -1.5255);
    EXPECT_EQ(c.reprojectionErrorPx, 0.157);
}

TEST(CameraCalibration, SurvivesASaveAndLoad) {
    CameraCalibration c = loadCameraCalibration(testing::sourcePath("calib/c270.yml"));
    c.date = "2026-12-12";
    const std::string path = ballplate::testing::scratchPath("saved.yml");
    saveCameraCalibration(path, c);
    const CameraCalibration back = loadCameraCalibration(path);
    EXPECT_EQ(back.imageSize, c.imageSize);
    for (int i = 0; i < 9; ++i)
        EXPECT_DOUBLE_EQ(back.cameraMatrix.val[i], c.cameraMatrix.val[i]);
    for (int i = 0; i < 5; ++i)
        EXPECT_DOUBLE_EQ(back.distortion[i], c.distortion[i]);
    EXPECT_EQ(back.date, "2026-12-12");
    EXPECT_EQ(back.board, c.board);
}

TEST(CameraCalibration, ImportsTheOldJson) {
    const std::string path = writeTemp("old.json", R"({"ret": 0.157,
        "mtx": [[703.43, 0, 336.37], [0, 704.04, 236.83], [0, 0, 1]],
        "dist": [[0.0214, 0.6879, -0.0037, 0.0029, -1.5255]]})");
    const CameraCalibration c = importLegacyJsonCalibration(path, {640, 480});
    EXPECT_DOUBLE_EQ(c.cameraMatrix(0, 2), 336.37);
    EXPECT_DOUBLE_EQ(c.distortion[2], -0.0037);
    EXPECT_EQ(c.reprojectionErrorPx, 0.157);
    const std::string broken =
        writeTemp("broken.json", R"({"ret": 0.1, "mtx": [[1, 2]], "dist": []})");
    try {
        importLegacyJsonCalibration(broken, {640, 480});
        FAIL();
    } catch (const config::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("mtx"), std::string::npos) << e.what();
    }
}

// Other tools write the distortion of OpenCV's richer models (8, 12, 14 coefficients) or the
// plain 4, as a row or a column, and often no residual: each is read as it is, and projects
// the same as OpenCV does with it; other lengths are refused naming the ones read.
TEST(CameraCalibration, ReadsEveryDistortionModelAndAnOptionalResidual) {
    const std::vector<double> model14 = {-0.21, 0.08,  0.001,   -0.0007, -0.012, 0.3,  0.05,
                                         0.02,  0.001, -0.0005, 0.0004,  0.0002, 0.01, -0.008};
    for (int n : {4, 5, 8, 12, 14}) {
        for (bool column : {false, true}) {
            const std::vector<double> d(model14.begin(), model14.begin() + n);
            std::string data;
            for (double v : d)
                data += (data.empty() ? "" : ", ") + std::to_string(v);
            const std::string path =
                writeTemp("model" + std::to_string(n) + ".yml",
                          "%YAML:1.0\n---\nimage_width: 1280\nimage_height: 720\n"
                          "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                          "   data: [ 900., 0., 640., 0., 905., 360., 0., 0., 1. ]\n"
                          "distortion_coefficients: !!opencv-matrix\n   rows: " +
                              std::to_string(column ? n : 1) +
                              "\n   cols: " + std::to_string(column ? 1 : n) +
                              "\n   dt: d\n   data: [ " + data + " ]\n");
            const CameraCalibration c = loadCameraCalibration(path);
            ASSERT_EQ(c.distortion.size(), static_cast<std::size_t>(n));
            for (int i = 0; i < n; ++i)
                EXPECT_NEAR(c.distortion[i], d[i], 1e-6) << n << " coefficients, #" << i;
            EXPECT_FALSE(c.reprojectionErrorPx) << "no residual in the file";
            // A point near the corner, where the higher terms matter, projects as OpenCV's own.
            std::vector<cv::Point3d> point = {{0.55, -0.3, 1.0}};
            std::vector<cv::Point2d> ours, theirs;
            cv::projectPoints(point, cv::Vec3d(), cv::Vec3d(), cv::Mat(c.cameraMatrix),
                              cv::Mat(c.distortion), ours);
            cv::projectPoints(point, cv::Vec3d(), cv::Vec3d(), cv::Mat(c.cameraMatrix), cv::Mat(d),
                              theirs);
            EXPECT_LT(cv::norm(ours[0] - theirs[0]), 1e-3) << n;
            const std::string saved = ballplate::testing::scratchPath("model_saved.yml");
            saveCameraCalibration(saved, c);
            EXPECT_EQ(loadCameraCalibration(saved).distortion.size(), static_cast<std::size_t>(n));
        }
    }
    const std::string six =
        writeTemp("model6.yml",
                  "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
                  "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                  "   data: [ 700., 0., 320., 0., 700., 240., 0., 0., 1. ]\n"
                  "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 6\n   dt: d\n"
                  "   data: [ 0., 0., 0., 0., 0., 0. ]\n");
    EXPECT_NE(rejection(six).find("needs 4, 5, 8, 12 or 14 values"), std::string::npos)
        << rejection(six);
}

TEST(CameraCalibration, ScalesToAnotherResolutionOfTheSameAspect) {
    const CameraCalibration c = loadCameraCalibration(testing::sourcePath("calib/c270.yml"));
    const CameraCalibration big = c.scaledTo({1280, 960});
    EXPECT_DOUBLE_EQ(big.cameraMatrix(0, 0), 2 * 703.43);
    EXPECT_DOUBLE_EQ(big.cameraMatrix(1, 1), 2 * 704.04);
    EXPECT_DOUBLE_EQ(big.cameraMatrix(0, 2), 2 * (336.37 + 0.5) - 0.5);  // pixel centres scale
    EXPECT_DOUBLE_EQ(big.distortion[0], c.distortion[0]);  // distortion is in normalised units
    const CameraCalibration back = big.scaledTo({640, 480});
    EXPECT_NEAR(back.cameraMatrix(0, 2), 336.37, 1e-12);
}

TEST(CameraCalibration, RefusesAnotherAspectRatio) {
    const CameraCalibration c = loadCameraCalibration(testing::sourcePath("calib/c270.yml"));
    EXPECT_THROW(c.scaledTo({1280, 720}), config::ConfigError);
}

TEST(CameraCalibration, ABrokenFileNamesTheFileAndTheKey) {
    const std::string yaml =
        "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
        "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n"
        "   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\navg_reprojection_error: 0.2\n";
    const std::string noMatrix = writeTemp("no_matrix.yml", yaml);
    const std::string message = rejection(noMatrix);
    EXPECT_NE(message.find(noMatrix), std::string::npos) << message;
    EXPECT_NE(message.find("camera_matrix: missing"), std::string::npos) << message;
    const std::string garbage = writeTemp("garbage.yml", "this: is: not [yaml");
    EXPECT_NE(rejection(garbage).find("not a readable"), std::string::npos);
    EXPECT_NE(rejection("/nonexistent/c.yml").find("cannot open"), std::string::npos);
    const std::string badWidth = writeTemp("bad_width.yml", "%YAML:1.0\n---\nimage_width: -3\n");
    EXPECT_NE(rejection(badWidth).find("image_width"), std::string::npos);
}

}  // namespace
}  // namespace ballplate::vision
