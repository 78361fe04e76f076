// The loop's rate on the twin headless and with the operator's window open, side by side in one
// run: at the camera's real-time pace (what the operator gets) and free-running (as fast as the
// computer allows, where any CPU the GUI takes shows at once).
// usage: gui_rate_bench [SECONDS per run, default 5]   (QT_QPA_PLATFORM=offscreen without a
// display)
#include <QApplication>
#include <QElapsedTimer>
#include <QTemporaryDir>
#include <QtTest>
#include <algorithm>
#include <cstdio>
#include <thread>
#include <vector>

#include "ballplate/common/median.hpp"
#include "ballplate/config/data_paths.hpp"
#include "ballplate/pipeline/loop_service.hpp"
#include "main_window.hpp"

using namespace ballplate;

namespace {

struct Rate {
    double hz = 0.0;
    double medianTickMs = 0.0;
};

Rate headless(const config::RigConfig& rig, const pipeline::TwinAssets& assets, double speed,
              double seconds) {
    pipeline::LoopService service(
        std::make_unique<pipeline::ControlLoop>(rig, assets.board, assets.camera,
                                                pipeline::makeTwinFeed(rig, assets, speed)),
        pipeline::LoopSettings{});
    std::thread worker([&] { service.run(); });
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    std::vector<double> ticks;
    const auto start = service.ticks();
    QElapsedTimer timer;
    timer.start();
    while (timer.elapsed() < seconds * 1000) {
        if (auto s = service.snapshots().take())
            ticks.push_back(1000 * s->timings.totalS);
        std::this_thread::sleep_for(std::chrono::milliseconds(40));  // what the GUI would take
    }
    const double hz = (service.ticks() - start) / (timer.elapsed() / 1000.0);
    service.stop();
    worker.join();
    return {hz, median(ticks)};
}

Rate withGui(const config::RigConfig& rig, const pipeline::TwinAssets& assets, double speed,
             double seconds) {
    QTemporaryDir dir;
    gui::GuiOptions options;
    options.twinSpeed = speed;
    options.sessionFile = dir.filePath("session.json");
    options.restoreSession = false;
    gui::MainWindow window(rig, assets, options);
    window.resize(1600, 1000);
    window.show();
    std::vector<double> ticks;
    QObject::connect(&window.host(), &gui::LoopHost::snapshotReady,
                     [&](gui::SnapshotPtr s) { ticks.push_back(1000 * s->timings.totalS); });
    QTest::qWait(500);
    ticks.clear();
    const auto start = window.host().loopTicks();
    QElapsedTimer timer;
    timer.start();
    QTest::qWait(static_cast<int>(seconds * 1000));
    const double hz = (window.host().loopTicks() - start) / (timer.elapsed() / 1000.0);
    window.close();
    return {hz, median(ticks)};
}

}  // namespace

int main(int argc, char** argv) {
    if (!qEnvironmentVariableIsSet("DISPLAY") && !qEnvironmentVariableIsSet("QT_QPA_PLATFORM"))
        qputenv("QT_QPA_PLATFORM", "offscreen");
    QApplication app(argc, argv);
    const double seconds = argc > 1 ? std::atof(argv[1]) : 5.0;
    const auto rig = config::loadRigConfig(config::findDataFile("calib/rig.json"));
    const auto assets = pipeline::loadTwinAssets();
    std::printf("%-26s %12s %12s %10s %16s %16s\n", "twin pace", "headless Hz", "GUI Hz",
                "GUI/headl.", "headless tick ms", "GUI tick ms");
    for (const auto& [name, speed] :
         {std::pair<const char*, double>{"real time (30 fps camera)", 1.0},
          {"free-running", 0.0}}) {
        const Rate h = headless(rig, assets, speed, seconds);
        const Rate g = withGui(rig, assets, speed, seconds);
        std::printf("%-26s %12.2f %12.2f %9.1f%% %16.2f %16.2f\n", name, h.hz, g.hz,
                    100.0 * g.hz / h.hz, h.medianTickMs, g.medianTickMs);
    }
    return 0;
}
