#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "ballplate/config/data_paths.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/vision/plate_board.hpp"
#include "commands.hpp"

namespace ballplate::app {
namespace {

constexpr const char* kBoardHelp = R"(usage: ballplate board --out DIR [--dpi N] [--board FILE]

Writes the printable plate sticker at true scale: DIR/plate_sticker.png (at N dpi, default 300)
and DIR/plate_sticker.svg (vector, in millimetres). Print at 100 % (no "fit to page"), then check
one square measures 36 mm.
)";

}  // namespace

int runBoardCommand(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::cout << kBoardHelp;
        return 0;
    }
    CliArgs args;
    args.option("--out", 1).option("--dpi", 1).option("--board", 1);
    args.parse(argc, argv, 2);
    const std::string dir = args.values("--out").at(0);
    const double dpi = args.numberOr("--dpi", 300);
    if (dpi < 72 || dpi > 1200 || dpi != static_cast<int>(dpi))
        throw UsageError("--dpi must be a whole number 72..1200");
    const vision::PlateBoard board = vision::loadPlateBoard(
        args.text("--board", config::findDataFile("calib/plate_board.json")));
    const auto files = vision::exportPlateSticker(board, dir, static_cast<int>(dpi));
    std::cout << "{\"png\": \"" << files.png << "\", \"svg\": \"" << files.svg
              << "\", \"pixels\": " << files.pixels << ", \"dpi\": " << dpi
              << ", \"diameter_mm\": " << board.plateRadiusM * 2000 << "}\n";
    return 0;
}

}  // namespace ballplate::app
