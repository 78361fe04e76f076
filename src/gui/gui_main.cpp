#include "gui_main.hpp"

#include <QApplication>
#include <QFileInfo>
#include <QIcon>
#include <QScreen>
#include <QTimer>
#include <atomic>
#include <csignal>
#include <cstdlib>
#include <string>

#include "ballplate/config/data_paths.hpp"
#include "ballplate/config/session_log.hpp"
#include "log_panel.hpp"
#include "main_window.hpp"

namespace ballplate::gui {
namespace {

std::atomic<bool> interrupted{false};

void onInterrupt(int) {
    interrupted = true;  // only a flag: the window closes from the event loop
}

}  // namespace

namespace {

std::string environment(const char* name) {
    const char* value = std::getenv(name);
    return value ? value : "";
}

// Qt aborts the process when its platform cannot connect; look before it tries. A local X
// display ":N" has its socket in /tmp/.X11-unix; a Wayland one in XDG_RUNTIME_DIR.
bool reachable(const std::string& x11, const std::string& wayland) {
    if (!wayland.empty()) {
        const std::string dir = environment("XDG_RUNTIME_DIR");
        if (wayland.front() == '/' ? QFileInfo::exists(QString::fromStdString(wayland))
                                   : QFileInfo::exists(QString::fromStdString(dir + "/" + wayland)))
            return true;
    }
    if (x11.empty())
        return false;
    if (x11.front() != ':')
        return true;  // a remote display: only Qt can tell
    const std::string number = x11.substr(1, x11.find('.') - 1);
    return QFileInfo::exists(QString::fromStdString("/tmp/.X11-unix/X" + number));
}

}  // namespace

bool displayAvailable() {
    if (!environment("QT_QPA_PLATFORM").empty())
        return true;
    return reachable(environment("DISPLAY"), environment("WAYLAND_DISPLAY"));
}

int runGui(int argc, char** argv, const config::RigConfig& rig, const std::string& rigFile,
           double twinSpeed, const std::string& twinFile) {
    QApplication app(argc, argv);
    bridgeQtMessagesToEventLog();
    config::openSessionLog("window");
    QApplication::setOrganizationName("ballplate");
    QApplication::setApplicationName("ballplate");
    QApplication::setDesktopFileName("ballplate");  // the installed .desktop entry
    QApplication::setWindowIcon(
        QIcon(QString::fromStdString(config::findDataFile("assets/ballplate.svg"))));
    GuiOptions options;
    options.twinSpeed = twinSpeed;
    options.rigFile = QString::fromStdString(rigFile);
    pipeline::TwinAssets assets = pipeline::loadTwinAssets();
    if (!twinFile.empty())
        assets.twin = twin::loadTwinParamsFile(twinFile);
    MainWindow window(rig, assets, options);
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
