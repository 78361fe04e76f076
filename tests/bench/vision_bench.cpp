// The old pipeline's method against the fast path, on the same rendered 1280×720 frames:
//   build/bench/vision_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Targets (vision issue): the fast path at least 5× faster and under 1.5 ms median per frame on
// one thread.
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "ballplate/common/units.hpp"
#include "ballplate/config/data_paths.hpp"
#include "ballplate/twin/camera_renderer.hpp"
#include "ballplate/vision/ball_detector.hpp"
#include "ballplate/vision/plate_detector.hpp"

namespace {

using namespace ballplate;

struct Frames {
    vision::PlateBoard board =
        vision::loadPlateBoard(config::findDataFile("calib/plate_board.json"));
    vision::CameraCalibration camera =
        vision::loadCameraCalibration(config::findDataFile("calib/twin_camera.yml"));
    std::vector<cv::Mat> images;
    Frames() {
        const twin::CameraRenderer renderer(camera, twin::CameraPose::lookingDown(0.5, 0.10),
                                            board);
        for (int k = 0; k < 30; ++k) {  // a second of a ball rolling across a gently moving plate
            const double t = k / 30.0;
            const kinematics::PlatePose plate{
                degToRad(4 * std::sin(t * 3)), degToRad(3 * std::cos(t * 2)), 0, 0, 0, 0.10};
            images.push_back(
                renderer.render(plate, {-0.06 + 0.12 * t, 0.03 * std::sin(t * 4)}, 0.02));
        }
    }
};

const Frames& frames() {
    static const Frames f;
    return f;
}

// The old Python program's pipeline: a new detector per frame, full-frame detection, the board
// pose, a full 600×600 warp of the plate square, and thresholding the warp with its default HSV
// window.
void OldPipeline(benchmark::State& state) {
    cv::setNumThreads(1);
    const Frames& f = frames();
    const auto charuco = f.board.charucoBoard();
    const cv::Mat k(f.camera.cameraMatrix), dist(f.camera.distortion);
    std::size_t i = 0;
    for (auto _ : state) {
        const cv::Mat& image = f.images[i++ % f.images.size()];
        auto parameters = cv::aruco::DetectorParameters::create();
        parameters->minMarkerDistanceRate = 0.03;
        cv::Mat gray;
        cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
        std::vector<std::vector<cv::Point2f>> markers;
        std::vector<int> ids;
        cv::aruco::detectMarkers(gray, charuco->dictionary, markers, ids, parameters);
        std::vector<cv::Point2f> corners;
        std::vector<int> cornerIds;
        cv::aruco::interpolateCornersCharuco(markers, ids, gray, charuco, corners, cornerIds, k,
                                             dist);
        cv::Vec3d rvec, tvec;
        cv::aruco::estimatePoseCharucoBoard(corners, cornerIds, charuco, k, dist, rvec, tvec);
        const std::vector<cv::Point3f> square{
            {-0.06f, -0.06f, 0}, {0.24f, -0.06f, 0}, {0.24f, 0.24f, 0}, {-0.06f, 0.24f, 0}};
        std::vector<cv::Point2f> projected;
        cv::projectPoints(square, rvec, tvec, k, dist, projected);
        const std::vector<cv::Point2f> target{{0, 0}, {600, 0}, {600, 600}, {0, 600}};
        cv::Mat top, hsv, mask;
        cv::warpPerspective(image, top, cv::getPerspectiveTransform(projected, target), {600, 600});
        cv::GaussianBlur(top, hsv, {3, 3}, 0);
        cv::cvtColor(hsv, hsv, cv::COLOR_BGR2HSV);
        cv::inRange(hsv, cv::Scalar(0, 128, 128), cv::Scalar(94, 255, 255), mask);
        const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {5, 5});
        cv::erode(mask, mask, kernel, {-1, -1}, 2);
        cv::dilate(mask, mask, kernel, {-1, -1}, 2);
        std::vector<std::vector<cv::Point>> contours;
        cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
        cv::Point2f centre;
        float radius = 0;
        if (!contours.empty()) {
            const auto largest = std::max_element(
                contours.begin(), contours.end(), [](const auto& a, const auto& b) {
                    return cv::contourArea(a) < cv::contourArea(b);
                });
            cv::minEnclosingCircle(*largest, centre, radius);
        }
        benchmark::DoNotOptimize(centre);
    }
}
BENCHMARK(OldPipeline)->Unit(benchmark::kMillisecond);

// This pipeline with its fast paths: the plate searched around its last pose, the ball thresholded
// around its prediction, no warp.
void FastPath(benchmark::State& state) {
    cv::setNumThreads(1);
    const Frames& f = frames();
    const vision::PlateDetector plates(f.board, f.camera);
    const vision::BallDetector balls(f.board, f.camera, vision::BallDetectorSettings{});
    vision::PlateObservation previous = plates.detect(f.images[0]);
    std::optional<cv::Point2d> predicted;
    std::size_t i = 0;
    for (auto _ : state) {
        const cv::Mat& image = f.images[i++ % f.images.size()];
        previous = plates.detect(image, previous);
        const vision::BallObservation ball = balls.detect(image, previous, predicted);
        predicted = ball.found ? std::optional<cv::Point2d>(ball.imageCentre) : std::nullopt;
        benchmark::DoNotOptimize(ball);
    }
}
BENCHMARK(FastPath)->Unit(benchmark::kMillisecond);

// The same without the windows, to show what the windows buy.
void FullFramePipeline(benchmark::State& state) {
    cv::setNumThreads(1);
    const Frames& f = frames();
    const vision::PlateDetector plates(f.board, f.camera);
    const vision::BallDetector balls(f.board, f.camera, vision::BallDetectorSettings{});
    std::size_t i = 0;
    for (auto _ : state) {
        const cv::Mat& image = f.images[i++ % f.images.size()];
        const vision::PlateObservation plate = plates.detect(image);
        benchmark::DoNotOptimize(balls.detect(image, plate));
    }
}
BENCHMARK(FullFramePipeline)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
