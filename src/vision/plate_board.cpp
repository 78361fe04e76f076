#include "ballplate/vision/plate_board.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "ballplate/config/json_fields.hpp"

namespace ballplate::vision {
namespace {

// Every predefined dictionary of OpenCV 4.6's aruco module, by the name OpenCV gives it.
const std::map<std::string, int>& dictionaries() {
    using namespace cv::aruco;
    static const std::map<std::string, int> table = {{"DICT_4X4_50", DICT_4X4_50},
                                                     {"DICT_4X4_100", DICT_4X4_100},
                                                     {"DICT_4X4_250", DICT_4X4_250},
                                                     {"DICT_4X4_1000", DICT_4X4_1000},
                                                     {"DICT_5X5_50", DICT_5X5_50},
                                                     {"DICT_5X5_100", DICT_5X5_100},
                                                     {"DICT_5X5_250", DICT_5X5_250},
                                                     {"DICT_5X5_1000", DICT_5X5_1000},
                                                     {"DICT_6X6_50", DICT_6X6_50},
                                                     {"DICT_6X6_100", DICT_6X6_100},
                                                     {"DICT_6X6_250", DICT_6X6_250},
                                                     {"DICT_6X6_1000", DICT_6X6_1000},
                                                     {"DICT_7X7_50", DICT_7X7_50},
                                                     {"DICT_7X7_100", DICT_7X7_100},
                                                     {"DICT_7X7_250", DICT_7X7_250},
                                                     {"DICT_7X7_1000", DICT_7X7_1000},
                                                     {"DICT_ARUCO_ORIGINAL", DICT_ARUCO_ORIGINAL},
                                                     {"DICT_APRILTAG_16h5", DICT_APRILTAG_16h5},
                                                     {"DICT_APRILTAG_25h9", DICT_APRILTAG_25h9},
                                                     {"DICT_APRILTAG_36h10", DICT_APRILTAG_36h10},
                                                     {"DICT_APRILTAG_36h11", DICT_APRILTAG_36h11}};
    return table;
}

std::string dictionaryNames() {
    std::string names;
    for (const auto& [name, id] : dictionaries())
        names += (names.empty() ? "" : ", ") + name;
    return names;
}

constexpr double kMmPerInch = 25.4;

}  // namespace

std::vector<std::string> arucoDictionaryNames() {
    std::vector<std::string> names;
    for (const auto& [name, id] : dictionaries())
        names.push_back(name);
    return names;
}

cv::Ptr<cv::aruco::Dictionary> arucoDictionary(const std::string& name) {
    return cv::aruco::getPredefinedDictionary(dictionaries().at(name));
}

cv::Ptr<cv::aruco::CharucoBoard> PlateBoard::charucoBoard() const {
    return cv::aruco::CharucoBoard::create(
        squaresX, squaresY, static_cast<float>(squareM), static_cast<float>(markerM),
        cv::aruco::getPredefinedDictionary(dictionaries().at(dictionaryName)));
}

cv::Ptr<cv::aruco::DetectorParameters> PlateBoard::detectorParameters() {
    auto parameters = cv::aruco::DetectorParameters::create();
    parameters->minMarkerDistanceRate = 0.03;
    // findMarkers refines the corners itself, in a window that suits each marker's size.
    parameters->cornerRefinementMethod = cv::aruco::CORNER_REFINE_NONE;
    return parameters;
}

namespace {

// OpenCV 4.6 refines a marker's corners in one fixed window (11×11 px) whatever the marker's
// size. On a marker 12 px across, whose cells are 1.5 px, that window takes in the marker's own
// bits and pulls corners by up to 5 px (OpenCV's tutorial photographs at half size: the corners
// interpolated from those markers were 10 px off, and the board's pose fitted at 2.5 px where
// it fits at 0.2). Here the window reaches at most two cells into the marker, so from 2.5 px
// cells on it is OpenCV's: one cell was worse than OpenCV's window on the ray-traced test
// frames (2 of 72 poses refused, none with it).
constexpr int kMaxMarkerWindowRadius = 5;
constexpr int kMarkerRefinementIterations = 30;  // OpenCV 4.6's defaults
constexpr double kMarkerRefinementEpsPx = 0.1;

int markerWindowRadius(double sidePx, int cellsAcross) {
    const double cellPx = sidePx / cellsAcross;
    return std::clamp(static_cast<int>(std::floor(2.0 * cellPx)), 1, kMaxMarkerWindowRadius);
}

void refineMarkerCorners(const cv::Mat& gray, std::vector<cv::Point2f>& quad, int radius) {
    cv::cornerSubPix(gray, quad, {radius, radius}, {-1, -1},
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT,
                                      kMarkerRefinementIterations, kMarkerRefinementEpsPx));
}

double meanSidePx(const std::vector<cv::Point2f>& quad) {
    double perimeterPx = 0.0;
    for (std::size_t k = 0; k < quad.size(); ++k)
        perimeterPx += cv::norm(quad[(k + 1) % quad.size()] - quad[k]);
    return perimeterPx / static_cast<double>(quad.size());
}

double shortestSidePx(const std::vector<cv::Point2f>& quad) {
    double shortestPx = 1e9;
    for (std::size_t k = 0; k < quad.size(); ++k)
        shortestPx = std::min(shortestPx, cv::norm(quad[(k + 1) % quad.size()] - quad[k]));
    return shortestPx;
}

}  // namespace

void findMarkers(const cv::Mat& gray, const cv::Ptr<cv::aruco::Dictionary>& dictionary,
                 std::vector<std::vector<cv::Point2f>>& corners, std::vector<int>& ids) {
    std::vector<std::vector<cv::Point2f>> found;
    std::vector<int> foundIds;
    // Made once: detection reads the settings only, and this runs on every frame.
    static const cv::Ptr<cv::aruco::DetectorParameters> parameters =
        PlateBoard::detectorParameters();
    cv::aruco::detectMarkers(gray, dictionary, found, foundIds, parameters);
    corners.clear();
    ids.clear();
    const int cellsAcross = dictionary->markerSize + 2 * parameters->markerBorderBits;
    for (std::size_t i = 0; i < found.size(); ++i) {
        std::vector<cv::Point2f>& quad = found[i];
        const int radius = markerWindowRadius(meanSidePx(quad), cellsAcross);
        // In OpenCV's own window a sliver along an edge collapses, which tells it from a marker.
        std::vector<cv::Point2f> wide = quad;
        refineMarkerCorners(gray, wide, kMaxMarkerWindowRadius);
        // A square's area is its side squared; a marker seen 78° off face-on keeps a fifth of
        // it, a sliver along the plate's rim (found in DICT_4X4_250 on the twin's frames) an
        // eighth.
        const double sidePx = meanSidePx(wide);
        if (shortestSidePx(wide) < 1.5 || cv::contourArea(wide) < 0.2 * sidePx * sidePx)
            continue;
        if (radius < kMaxMarkerWindowRadius)
            refineMarkerCorners(gray, quad, radius);
        else
            quad = std::move(wide);
        corners.push_back(std::move(quad));
        ids.push_back(foundIds[i]);
    }
}

std::string PlateBoard::describe() const {
    std::ostringstream text;
    text << "ChArUco " << squaresX << "x" << squaresY << " " << dictionaryName << " square "
         << squareM * 1000 << " mm marker " << markerM * 1000 << " mm";
    return text.str();
}

PlateBoard loadPlateBoard(const std::string& path) {
    const nlohmann::json json = config::readJsonFile(path);
    const config::JsonFields f(json, path);
    f.requireSchemaVersion(1);
    PlateBoard b;
    b.dictionaryName = f.text("dictionary");
    if (!dictionaries().count(b.dictionaryName))
        f.fail("dictionary", "unknown ArUco dictionary '" + b.dictionaryName +
                                 "'; OpenCV 4.6 has " + dictionaryNames());
    // 3 squares is the least a ChArUco board has; 40 a side fills a plate with 1 cm squares
    // (1000 squares took OpenCV 1.8 GB before it asserted).
    b.squaresX = f.integerIn("squares_x", 3, 40);
    b.squaresY = f.integerIn("squares_y", 3, 40);
    // A ChArUco board puts a marker in every other square; the dictionary must have as many.
    const int markers = b.squaresX * b.squaresY / 2;
    const int codes =
        cv::aruco::getPredefinedDictionary(dictionaries().at(b.dictionaryName))->bytesList.rows;
    if (markers > codes)
        f.fail("dictionary", b.dictionaryName + " has " + std::to_string(codes) + " markers; a " +
                                 std::to_string(b.squaresX) + "x" + std::to_string(b.squaresY) +
                                 " board needs " + std::to_string(markers));
    b.squareM = f.numberIn("square_m", 0.002, 0.5, "m");
    b.markerM = f.positive("marker_m");
    if (b.markerM >= b.squareM)
        f.fail("marker_m", "must be smaller than square_m");
    const auto centre = f.numbers("plate_centre_in_board_m");
    if (centre.size() != 2)
        f.fail("plate_centre_in_board_m", "needs [x, y]");
    // Where the plate's centre sits on the print: on the board, which is at most 40 squares
    // of 0.5 m; the plate itself is a rig's (at most 0.5 m in radius).
    const double boardM = std::max(b.squaresX, b.squaresY) * b.squareM;
    if (centre[0] < 0.0 || centre[1] < 0.0 || centre[0] > boardM || centre[1] > boardM)
        f.fail("plate_centre_in_board_m",
               "must lie on the board (0.." + std::to_string(boardM) + " m)");
    b.plateCentreInBoardM = {centre[0], centre[1]};
    b.plateRadiusM = f.numberIn("plate_radius_m", 0.01, 0.5, "m");
    f.rejectUnknownKeys();
    return b;
}

PlateSticker renderPlateStickerMapped(const PlateBoard& board, int dpi) {
    const double pxPerM = dpi / kMmPerInch * 1000.0;
    const int side = static_cast<int>(std::lround(2 * board.plateRadiusM * pxPerM));
    cv::Mat sticker(side, side, CV_8UC1, cv::Scalar(255));
    // The board image at exact scale, placed so the plate centre is the sticker's centre (to
    // the nearest pixel: the mapping below says where it really is).
    const cv::Size boardPx(static_cast<int>(std::lround(board.squaresX * board.squareM * pxPerM)),
                           static_cast<int>(std::lround(board.squaresY * board.squareM * pxPerM)));
    cv::Mat boardImage;
    board.charucoBoard()->draw(boardPx, boardImage, 0, 1);
    const cv::Point origin(
        static_cast<int>(std::lround(side / 2.0 - board.plateCentreInBoardM.x * pxPerM)),
        static_cast<int>(std::lround(side / 2.0 - board.plateCentreInBoardM.y * pxPerM)));
    boardImage.copyTo(sticker(cv::Rect(origin, boardPx)));
    const cv::Point centre(side / 2, side / 2);
    const int line = std::max(1, static_cast<int>(std::lround(0.0005 * pxPerM)));  // 0.5 mm
    cv::circle(sticker, centre, side / 2 - line, cv::Scalar(0), line, cv::LINE_AA);
    const int arm = static_cast<int>(std::lround(0.004 * pxPerM));
    cv::line(sticker, centre - cv::Point(arm, 0), centre + cv::Point(arm, 0), cv::Scalar(128),
             line);
    cv::line(sticker, centre - cv::Point(0, arm), centre + cv::Point(0, arm), cv::Scalar(128),
             line);
    // Pixel (u, v) covers [u, u + 1) × [v, v + 1): the board's edge is the origin pixel's edge,
    // half a pixel before its centre, and its scale is that of the whole squares drawn.
    const double xPxPerM = boardPx.width / (board.squaresX * board.squareM);
    const double yPxPerM = boardPx.height / (board.squaresY * board.squareM);
    const cv::Matx33d pixelToPlateM(
        1 / xPxPerM, 0, (0.5 - origin.x) / xPxPerM - board.plateCentreInBoardM.x, 0, -1 / yPxPerM,
        board.plateCentreInBoardM.y - (0.5 - origin.y) / yPxPerM, 0, 0, 1);
    return {sticker, pixelToPlateM};
}

cv::Mat renderPlateSticker(const PlateBoard& board, int dpi) {
    return renderPlateStickerMapped(board, dpi).image;
}

std::string plateStickerSvg(const PlateBoard& board) {
    // Built from the same raster the PNG uses, at one pixel per 0.1 mm, cell by cell: every
    // square and marker bit is a whole number of cells, so the SVG is exact.
    constexpr double kCellMm = 0.1;
    const auto charuco = board.charucoBoard();
    const int cellsPerSquare = static_cast<int>(std::lround(board.squareM * 1000 / kCellMm));
    cv::Mat image;
    charuco->draw({board.squaresX * cellsPerSquare, board.squaresY * cellsPerSquare}, image, 0, 1);
    const double diameterMm = 2 * board.plateRadiusM * 1000;
    const double originX = diameterMm / 2 - board.plateCentreInBoardM.x * 1000;
    const double originY = diameterMm / 2 - board.plateCentreInBoardM.y * 1000;
    std::ostringstream svg;
    svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << diameterMm << "mm\" height=\""
        << diameterMm << "mm\" viewBox=\"0 0 " << diameterMm << " " << diameterMm << "\">\n"
        << "<title>ballplate plate sticker: " << board.describe() << "</title>\n"
        << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<g fill=\"black\">\n";
    // Runs of black cells per row become one rectangle each.
    for (int y = 0; y < image.rows; ++y) {
        for (int x = 0; x < image.cols;) {
            if (image.at<uchar>(y, x) >= 128) {
                ++x;
                continue;
            }
            int end = x;
            while (end < image.cols && image.at<uchar>(y, end) < 128)
                ++end;
            svg << "<rect x=\"" << originX + x * kCellMm << "\" y=\"" << originY + y * kCellMm
                << "\" width=\"" << (end - x) * kCellMm << "\" height=\"" << kCellMm << "\"/>\n";
            x = end;
        }
    }
    const double r = diameterMm / 2;
    svg << "</g>\n<circle cx=\"" << r << "\" cy=\"" << r << "\" r=\"" << r - 0.5
        << "\" fill=\"none\" stroke=\"black\" stroke-width=\"0.5\"/>\n"
        << "<path d=\"M" << r - 4 << " " << r << "h8M" << r << " " << r - 4
        << "v8\" stroke=\"gray\" stroke-width=\"0.5\"/>\n</svg>\n";
    return svg.str();
}

StickerFiles exportPlateSticker(const PlateBoard& board, const std::string& dir, int dpi) {
    StickerFiles files{dir + "/plate_sticker.png", dir + "/plate_sticker.svg", 0};
    const cv::Mat sticker = renderPlateSticker(board, dpi);
    // PNG's pHYs chunk is not written by OpenCV, so the print size is stated by the caller.
    if (!cv::imwrite(files.png, sticker))
        throw config::ConfigError(files.png + ": cannot write");
    config::writeFileAtomically(files.svg, plateStickerSvg(board));
    files.pixels = sticker.cols;
    return files;
}

}  // namespace ballplate::vision
