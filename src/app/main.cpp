#include <iostream>
#include <string>
#include <vector>

#include "ballplate/common/event_log.hpp"
#include "ballplate/common/version.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/config/session_log.hpp"
#include "ballplate/link/firmware_flasher.hpp"
#include "ballplate/link/serial_port.hpp"
#include "ballplate/twin/twin_params.hpp"
#include "commands.hpp"
#include "gui_main.hpp"

namespace {

constexpr const char* kUsage = R"(usage: ballplate [COMMAND] [OPTIONS]

With no command, opens the operator's window on the digital twin when a display is present;
without one, runs the twin headless and prints how it balances.
--version prints this build's version and the firmware it ships.
Commands (each takes --help):
  gui    the operator's window (--twin-speed X: the twin's clock against the wall, default 1;
         --twin FILE; --rig FILE)
  ik     servo angles for a plate tilt
  fk     plate pose for three servo angles
  sim    run a closed-loop scenario on the digital twin
  tune   design controller gains for a settling time and overshoot, on the twin
  commission
         measure the rig with its own camera (servos, trims, maps, timing, ball), fit the twin
  ports  list the serial ports present
  link   talk to the firmware on a serial port (ping, status, set, settings, …)
  board  write the printable plate sticker (PNG and SVG)
  render render the twin's camera frames for a scenario, with ground truth
  live   run the live pipeline (rendered camera, vision, control) headless on the twin
  vision run the plate and ball pipeline on a video or image folder, as CSV
  flash  put the firmware on an Uno (avrdude) and check its version
  paths  where the shipped data and the user's files are
Anywhere on the line, --log-level LEVEL (debug, info, warning, error, off) sets what the
session log records and echoes it to stderr. The window and the commands that reach a rig
(link, flash, commission) keep a session log in the user's state folder (ballplate paths).
)";

constexpr const char* kGuiHelp = R"(usage: ballplate gui [--twin-speed X] [--twin FILE] [--rig FILE]

Opens the operator's window, on the digital twin until a camera or a serial rig is chosen.
Needs a display (X11 or Wayland; QT_QPA_PLATFORM=offscreen also counts as one).
  --twin-speed X  the twin's clock against the wall: 1 real time (default), 0 as fast as it goes
  --twin FILE     the twin's parameters (a twin parameter file, e.g. from ballplate commission)
  --rig FILE      the rig file (default calib/rig.json)
Esc or Space stops the plate at any time.
)";

int runGuiCommand(int argc, char** argv, int first) {
    using namespace ballplate::app;
    if (wantsHelp(argc, argv, first)) {
        std::cout << kGuiHelp;
        return 0;
    }
    if (!ballplate::gui::displayAvailable()) {
        std::cerr << "ballplate gui: no display to open a window on (DISPLAY and WAYLAND_DISPLAY "
                     "reach none); "
                     "run under a desktop, set QT_QPA_PLATFORM=offscreen, or use `ballplate "
                     "live` for a headless run\n";
        return 69;
    }
    CliArgs args;
    args.option("--twin-speed", 1).option("--twin", 1);
    declareRigOption(args);
    args.parse(argc, argv, first);
    const ballplate::config::RigConfig rig = loadRigFromArgs(args);
    const double speed = args.has("--twin-speed") ? args.number("--twin-speed") : 1.0;
    if (!(speed >= 0.0))
        throw UsageError("--twin-speed must be >= 0");
    const std::string twinFile = args.text("--twin", "");
    if (!twinFile.empty())
        ballplate::twin::loadTwinParamsFile(twinFile);  // refused here, before any window
    int qtArgc = 1;  // Qt sees only the program name; our options are parsed above
    return ballplate::gui::runGui(qtArgc, argv, rig, rigPathFromArgs(args), speed, twinFile);
}

int dispatch(int argc, char** argv) {
    using namespace ballplate::app;
    if (argc >= 2 && (std::string(argv[1]) == "--version" || std::string(argv[1]) == "version")) {
        std::cout << "ballplate " << ballplate::common::appVersion() << " (firmware "
                  << ballplate::link::shippedFirmwareVersion() << ")\n";
        return 0;
    }
    if (argc < 2 || std::string(argv[1]).rfind("--", 0) == 0) {
        if (wantsHelp(argc, argv, 1)) {
            std::cout << kUsage;
            return 0;
        }
        if (ballplate::gui::displayAvailable())
            return runGuiCommand(argc, argv, 1);
        return runHeadlessDemo(argc, argv);
    }
    if (std::string(argv[1]) == "gui")
        return runGuiCommand(argc, argv, 2);
    const std::string command = argv[1];
    // What reaches a rig or writes its files is on record, as the window's sessions are.
    if ((command == "link" || command == "flash" || command == "commission") &&
        !wantsHelp(argc, argv, 2))
        ballplate::config::openSessionLog(command);
    if (command == "ik")
        return runIkCommand(argc, argv);
    if (command == "fk")
        return runFkCommand(argc, argv);
    if (command == "sim")
        return runSimCommand(argc, argv);
    if (command == "tune")
        return runTuneCommand(argc, argv);
    if (command == "commission")
        return runCommissionCommand(argc, argv);
    if (command == "ports")
        return runPortsCommand(argc, argv);
    if (command == "link")
        return runLinkCommand(argc, argv);
    if (command == "board")
        return runBoardCommand(argc, argv);
    if (command == "vision")
        return runVisionCommand(argc, argv);
    if (command == "live")
        return runLiveCommand(argc, argv);
    if (command == "render")
        return runRenderCommand(argc, argv);
    if (command == "flash")
        return runFlashCommand(argc, argv);
    if (command == "paths")
        return runPathsCommand(argc, argv);
    if (command == "help") {
        std::cout << kUsage;
        return 0;
    }
    throw UsageError("unknown command '" + command + "'");
}

// Takes --log-level LEVEL (or --log-level=LEVEL) off the line, wherever it is, and applies it:
// the session log records LEVEL and above, and echoes them to stderr.
std::vector<char*> applyLogLevel(int argc, char** argv) {
    using ballplate::app::UsageError;
    namespace common = ballplate::common;
    std::vector<char*> kept;
    bool echoing = false;
    for (int i = 0; i < argc; ++i) {
        const std::string arg = argv[i];
        const bool spaced = arg == "--log-level";
        if (!spaced && arg.rfind("--log-level=", 0) != 0) {
            kept.push_back(argv[i]);
            continue;
        }
        if (spaced && i + 1 >= argc)
            throw UsageError("--log-level needs a level: debug, info, warning, error or off");
        const std::string value =
            spaced ? argv[++i] : arg.substr(std::string("--log-level=").size());
        const auto level = common::parseLogLevel(value);
        if (!level)
            throw UsageError("--log-level " + value +
                             ": not a level (debug, info, warning, error or off)");
        common::EventLog::global().setLevel(*level);
        common::EventLog::global().echoToStderr(*level != common::LogLevel::Off);
        echoing = *level != common::LogLevel::Off;
    }
    // A file read in an older format is worth a line even when nothing else is echoed.
    if (!echoing)
        common::EventLog::global().addListener([](const common::LogEvent& event) {
            if (event.category == "files" && event.level >= common::LogLevel::Warning)
                std::cerr << "ballplate: note: " << event.message << "\n";
        });
    kept.push_back(nullptr);
    return kept;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        std::vector<char*> args = applyLogLevel(argc, argv);
        return dispatch(static_cast<int>(args.size()) - 1, args.data());
    } catch (const ballplate::app::UsageError& e) {
        std::cerr << "ballplate: " << e.what() << " (see ballplate --help)\n";
        return 64;
    } catch (const ballplate::link::LinkError& e) {
        std::cerr << "ballplate: " << e.what() << "\n";
        return 69;
    } catch (const ballplate::config::ConfigError& e) {
        std::cerr << "ballplate: " << e.what() << "\n";
        return 65;
    } catch (const std::exception& e) {
        std::cerr << "ballplate: " << e.what() << "\n";
        return 70;
    }
}
