#include "ballplate/vision/board_diagnosis.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "ballplate/vision/plate_detector.hpp"

namespace ballplate::vision {
namespace {

std::vector<int> markerIdsIn(const cv::Mat& gray,
                             const cv::Ptr<cv::aruco::Dictionary>& dictionary) {
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    findMarkers(gray, dictionary, corners, ids);
    return ids;
}

std::string size(int x, int y) {
    return std::to_string(x) + "×" + std::to_string(y);
}

// A pose a board can be trusted with: enough corners, fitting within a pixel.
bool poseFits(const cv::Mat& image, const PlateBoard& board, const CameraCalibration& camera) {
    const PlateObservation seen = PlateDetector(board, camera).detect(image);
    return seen.found && !seen.fromMarkers && seen.corners >= 6 && seen.reprojectionPx < 1.0;
}

}  // namespace

std::string diagnoseBoard(const cv::Mat& image, const PlateBoard& board,
                          const CameraCalibration& camera) {
    cv::Mat gray = image;
    if (image.channels() == 3)
        cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
    const std::vector<int> ids = markerIdsIn(gray, arucoDictionary(board.dictionaryName));
    if (ids.empty()) {
        // Markers of another dictionary: the board file names the wrong one.
        // The larger dictionaries of a kind begin with the smaller ones' codes: among those that
        // see as many, the smallest is the likeliest print.
        std::string best;
        std::size_t most = 1;  // one stray "marker" in a textured scene is no evidence
        int bestCodes = 0;
        for (const std::string& name : arucoDictionaryNames()) {
            if (name == board.dictionaryName)
                continue;
            const auto dictionary = arucoDictionary(name);
            const std::size_t seen = markerIdsIn(gray, dictionary).size();
            const int codes = dictionary->bytesList.rows;
            if (seen > most || (seen == most && !best.empty() && codes < bestCodes)) {
                most = seen;
                best = name;
                bestCodes = codes;
            }
        }
        if (!best.empty())
            return "no " + board.dictionaryName + " markers, but " + std::to_string(most) + " of " +
                   best + ": does the board file name the printed dictionary?";
        return "no markers of any dictionary seen: is the board in view, lit and in focus?";
    }
    const int boardMarkers = board.squaresX * board.squaresY / 2;
    const int highest = *std::max_element(ids.begin(), ids.end());
    const int lowest = *std::min_element(ids.begin(), ids.end());
    if (lowest >= boardMarkers)
        return "markers seen (ids " + std::to_string(lowest) + "–" + std::to_string(highest) +
               "), but none of this board's ids (0–" + std::to_string(boardMarkers - 1) + ")";
    if (poseFits(image, board, camera))
        return {};
    // The markers are this board's kind but no pose fits its layout: find a size that fits.
    const int codes = arucoDictionary(board.dictionaryName)->bytesList.rows;
    for (int x = 3; x <= 12; ++x) {
        for (int y = 3; y <= 12; ++y) {
            if ((x == board.squaresX && y == board.squaresY) || x * y / 2 <= highest ||
                x * y / 2 > codes)
                continue;
            PlateBoard other = board;
            other.squaresX = x;
            other.squaresY = y;
            if (poseFits(image, other, camera))
                return "board " + size(board.squaresX, board.squaresY) +
                       " expected, the markers fit " + size(x, y) +
                       ": is the board file's size right?";
        }
    }
    return std::to_string(ids.size()) + " of this board's markers seen, but no pose fits a " +
           size(board.squaresX, board.squaresY) + " board of them";
}

}  // namespace ballplate::vision
