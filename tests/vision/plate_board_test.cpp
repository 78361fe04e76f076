#include <gtest/gtest.h>
#include <fstream>

#include "../test_paths.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/vision/plate_board.hpp"

#include <opencv2/imgcodecs.hpp>

namespace ballplate::vision {
namespace {

PlateBoard shipped() {
    return loadPlateBoard(testing::sourcePath("calib/plate_board.json"));
}

TEST(PlateBoard, ShippedFileIsTheSpecBoard) {
    const PlateBoard b = shipped();
    EXPECT_EQ(b.dictionaryName, "DICT_4X4_50");
    EXPECT_EQ(b.squaresX, 5);
    EXPECT_DOUBLE_EQ(b.squareM, 0.036);
    EXPECT_DOUBLE_EQ(b.markerM, 0.030);
    EXPECT_EQ(b.charucoBoard()->ids.size(), 12u);     // ids 0..11
    EXPECT_DOUBLE_EQ(b.plateCentreInBoardM.x, 0.09);  // the board is centred on the plate
}

TEST(PlateBoard, StickerIsAtTrueScale) {
    const cv::Mat sticker = renderPlateSticker(shipped(), 300);
    // 300 mm at 300 dpi.
    EXPECT_EQ(sticker.cols, 3543);
    EXPECT_EQ(sticker.rows, 3543);
}

// The detector settings must find every marker of the printed board.
TEST(PlateBoard, EveryMarkerOnTheStickerIsDetected) {
    const PlateBoard b = shipped();
    const cv::Mat sticker = renderPlateSticker(b, 150);
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(sticker, b.charucoBoard()->dictionary, corners, ids,
                             PlateBoard::detectorParameters());
    std::sort(ids.begin(), ids.end());
    EXPECT_EQ(ids, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}));
    // Each marker is 30 mm: at 150 dpi, 177 px a side.
    for (const auto& marker : corners)
        EXPECT_NEAR(cv::norm(marker[1] - marker[0]), 30 / 25.4 * 150, 3.0);
}

// The printable file in assets/ must be the board in calib/: regenerate it with
// `ballplate board --out assets` whenever the board changes.
TEST(PlateBoard, ShippedStickerMatchesTheBoardFile) {
    const cv::Mat shippedPng =
        cv::imread(testing::sourcePath("assets/plate_sticker.png"), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(shippedPng.empty());
    const cv::Mat rendered = renderPlateSticker(shipped(), 300);
    ASSERT_EQ(shippedPng.size(), rendered.size());
    EXPECT_EQ(cv::countNonZero(shippedPng != rendered), 0);
}

TEST(PlateBoard, SvgIsInMillimetresAndHoldsTheBoard) {
    const std::string svg = plateStickerSvg(shipped());
    EXPECT_NE(svg.find("width=\"300mm\""), std::string::npos);
    EXPECT_NE(svg.find("<circle"), std::string::npos);
    EXPECT_GT(std::count(svg.begin(), svg.end(), '\n'), 500);  // squares and marker bits
}

TEST(PlateBoard, BadFieldsAreNamed) {
    const std::string path = ::testing::TempDir() + "board.json";
    std::ofstream(path) << R"({"schema_version": 1, "dictionary": "DICT_9X9_1", "squares_x": 5,
        "squares_y": 5, "square_m": 0.036, "marker_m": 0.030,
        "plate_centre_in_board_m": [0.09, 0.09], "plate_radius_m": 0.15})";
    try {
        loadPlateBoard(path);
        FAIL();
    } catch (const config::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("dictionary"), std::string::npos);
    }
}

// A board of 1000 squares a side took OpenCV 1.8 GB before it asserted: refused by its range.
TEST(PlateBoard, ABoardTooLargeForAPlateIsRefusedBeforeOpenCvBuildsIt) {
    const std::string path = ::testing::TempDir() + "huge_board.json";
    std::ofstream(path) << R"({"schema_version": 1, "dictionary": "DICT_4X4_50", "squares_x": 1000,
        "squares_y": 1000, "square_m": 0.036, "marker_m": 0.030,
        "plate_centre_in_board_m": [0.09, 0.09], "plate_radius_m": 0.15})";
    try {
        loadPlateBoard(path);
        FAIL();
    } catch (const config::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("squares_x: must be within 3..40"), std::string::npos)
            << e.what();
    }
}

}  // namespace
}  // namespace ballplate::vision
