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
    const std::string path = ballplate::testing::scratchPath("board.json");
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

std::string boardFile(const std::string& dictionary, int squares) {
    const std::string path = ballplate::testing::scratchPath("dictionary_board.json");
    std::ofstream(path) << R"({"schema_version": 1, "dictionary": ")" << dictionary
                        << R"(", "squares_x": )" << squares << R"(, "squares_y": )" << squares
                        << R"(, "square_m": 0.036, "marker_m": 0.030,
        "plate_centre_in_board_m": [0.09, 0.09], "plate_radius_m": 0.15})";
    return path;
}

std::string refusal(const std::string& path) {
    try {
        loadPlateBoard(path);
    } catch (const config::ConfigError& e) {
        return e.what();
    }
    return "loaded";
}

// Every predefined dictionary of OpenCV 4.6 by its name: each gives a board of that many bits
// and codes, whose printed markers are found; an unknown name lists the ones there are, and a
// dictionary with fewer codes than the board has markers is refused before OpenCV asserts.
TEST(PlateBoard, EveryPredefinedDictionaryIsKnownByItsName) {
    struct Known {
        const char* name;
        int bits, codes;
    };
    const Known all[] = {{"DICT_4X4_50", 4, 50},           {"DICT_4X4_100", 4, 100},
                         {"DICT_4X4_250", 4, 250},         {"DICT_4X4_1000", 4, 1000},
                         {"DICT_5X5_50", 5, 50},           {"DICT_5X5_100", 5, 100},
                         {"DICT_5X5_250", 5, 250},         {"DICT_5X5_1000", 5, 1000},
                         {"DICT_6X6_50", 6, 50},           {"DICT_6X6_100", 6, 100},
                         {"DICT_6X6_250", 6, 250},         {"DICT_6X6_1000", 6, 1000},
                         {"DICT_7X7_50", 7, 50},           {"DICT_7X7_100", 7, 100},
                         {"DICT_7X7_250", 7, 250},         {"DICT_7X7_1000", 7, 1000},
                         {"DICT_ARUCO_ORIGINAL", 5, 1024}, {"DICT_APRILTAG_16h5", 4, 30},
                         {"DICT_APRILTAG_25h9", 5, 35},    {"DICT_APRILTAG_36h10", 6, 2320},
                         {"DICT_APRILTAG_36h11", 6, 587}};
    for (const Known& k : all) {
        const PlateBoard b = loadPlateBoard(boardFile(k.name, 5));
        const auto dictionary = b.charucoBoard()->dictionary;
        EXPECT_EQ(dictionary->markerSize, k.bits) << k.name;
        EXPECT_EQ(dictionary->bytesList.rows, k.codes) << k.name;
        std::vector<std::vector<cv::Point2f>> corners;
        std::vector<int> ids;
        cv::aruco::detectMarkers(renderPlateSticker(b, 150), dictionary, corners, ids,
                                 PlateBoard::detectorParameters());
        EXPECT_EQ(ids.size(), 12u) << k.name;
    }
    const std::string unknown = refusal(boardFile("DICT_9X9_1", 5));
    EXPECT_NE(unknown.find("unknown ArUco dictionary 'DICT_9X9_1'"), std::string::npos) << unknown;
    EXPECT_NE(unknown.find("DICT_7X7_100"), std::string::npos) << unknown;
    EXPECT_NE(unknown.find("DICT_APRILTAG_36h11"), std::string::npos) << unknown;
    const std::string tooFew = refusal(boardFile("DICT_APRILTAG_16h5", 9));
    EXPECT_NE(tooFew.find("DICT_APRILTAG_16h5 has 30 markers; a 9x9 board needs 40"),
              std::string::npos)
        << tooFew;
}

// A board of 1000 squares a side took OpenCV 1.8 GB before it asserted: refused by its range.
TEST(PlateBoard, ABoardTooLargeForAPlateIsRefusedBeforeOpenCvBuildsIt) {
    const std::string path = ballplate::testing::scratchPath("huge_board.json");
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
