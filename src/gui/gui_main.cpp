#include "gui_main.hpp"

#include <QApplication>
#include <QScreen>
#include <QTimer>
#include <atomic>
#include <csignal>
#include <cstdlib>

#include "main_window.hpp"

namespace ballplate::gui {
namespace {

std::atomic<bool> interrupted{false};

void onInterrupt(int) {
    interrupted = true;  // only a flag: the window closes from the event loop
}

}  // namespace

bool displayAvailable() {
    for (const char* name : {"DISPLAY", "WAYLAND_DISPLAY", "QT_QPA_PLATFORM"}) {
        const char* value = std::getenv(name);
        if (value && *value)
            return true;
    }
    return false;
}

int runGui(int argc, char** argv, const config::RigConfig& rig, double twinSpeed) {
    QApplication app(argc, argv);
    QApplication::setOrganizationName("ballplate");
    QApplication::setApplicationName("ballplate");
    const std::string exe = argc > 0 ? argv[0] : "";
    GuiOptions options;
    options.twinSpeed = twinSpeed;
    MainWindow window(rig, pipeline::loadTwinAssets(exe), options);
    // Most of the screen, whatever its size: the panels scroll when squeezed.
    const QRect screen = QApplication::primaryScreen()->availableGeometry();
    window.resize(std::min(1600, screen.width() * 9 / 10),
                  std::min(1000, screen.height() * 9 / 10));
    window.show();
    // Ctrl-C or a kill closes the window properly: the plate is levelled, the session saved.
    std::signal(SIGINT, onInterrupt);
    std::signal(SIGTERM, onInterrupt);
    QTimer watch;
    QObject::connect(&watch, &QTimer::timeout, &window, [&window] {
        if (interrupted)
            window.close();
    });
    watch.start(100);
    return app.exec();
}

}  // namespace ballplate::gui
