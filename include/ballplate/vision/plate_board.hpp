#pragma once

#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <string>
#include <vector>

namespace ballplate::vision {

/// The ChArUco board printed on the plate (calib/plate_board.json), and where the plate is.
struct PlateBoard {
    std::string dictionaryName;  ///< e.g. "DICT_4X4_50"
    int squaresX = 0;
    int squaresY = 0;
    double squareM = 0.0;
    double markerM = 0.0;
    cv::Point2d plateCentreInBoardM;  ///< the plate's centre in board coordinates
    double plateRadiusM = 0.0;

    /// The OpenCV board.
    cv::Ptr<cv::aruco::CharucoBoard> charucoBoard() const;
    /// Marker detection settings that find every marker of this board, unrefined (findMarkers
    /// refines). (OpenCV 4.6's default minMarkerDistanceRate of 0.05 is tuned for sparser
    /// layouts; 0.03 is used here.)
    static cv::Ptr<cv::aruco::DetectorParameters> detectorParameters();
    /// One line describing the board, for calibration files.
    std::string describe() const;
};

/// The names of OpenCV 4.6's predefined ArUco dictionaries, as board files name them.
std::vector<std::string> arucoDictionaryNames();
/// The predefined dictionary `name`; throws std::out_of_range for an unknown name.
cv::Ptr<cv::aruco::Dictionary> arucoDictionary(const std::string& name);

/// Reads and checks a board file; throws config::ConfigError naming the file and the field.
PlateBoard loadPlateBoard(const std::string& path);

/// The ArUco markers of `dictionary` in `gray`, found with PlateBoard's detector settings, their
/// corners refined to sub-pixel in a window reaching at most two of the marker's cells in (and
/// never wider than OpenCV's own). A quad that collapses in OpenCV's window (a sliver along an
/// edge, not a marker) is dropped.
void findMarkers(const cv::Mat& gray, const cv::Ptr<cv::aruco::Dictionary>& dictionary,
                 std::vector<std::vector<cv::Point2f>>& corners, std::vector<int>& ids);

/// The printable plate sticker at true scale: white, the board centred, the plate's circle and a
/// centre mark, as an 8-bit image at `dpi`.
cv::Mat renderPlateSticker(const PlateBoard& board, int dpi);

/// A sticker image with where the plate lies in it.
struct PlateSticker {
    cv::Mat image;  ///< as renderPlateSticker gives it
    /// Pixel coordinates (OpenCV's: pixel (u, v)'s centre at (u, v)) → plate metres (+y up),
    /// exact for the board as drawn: its placement is rounded to whole pixels.
    cv::Matx33d pixelToPlateM;
};
/// renderPlateSticker with the mapping from its pixels to the plate (a renderer's texture).
PlateSticker renderPlateStickerMapped(const PlateBoard& board, int dpi);

/// The same sticker as SVG, in millimetres (exact at any printer resolution).
std::string plateStickerSvg(const PlateBoard& board);

/// The files exportPlateSticker wrote.
struct StickerFiles {
    std::string png, svg;
    int pixels = 0;  ///< the PNG's side
};

/// Writes DIR/plate_sticker.png (at `dpi`) and DIR/plate_sticker.svg, the sticker to print at
/// 100 %. Throws config::ConfigError if either cannot be written.
StickerFiles exportPlateSticker(const PlateBoard& board, const std::string& dir, int dpi);

}  // namespace ballplate::vision
