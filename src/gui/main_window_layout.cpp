#include "main_window.hpp"

// MainWindow: its docks, their default layout and how it is sized to the window.

#include <QDockWidget>
#include <QLayout>
#include <QScrollArea>
#include <QShowEvent>
#include <QTabBar>
#include <QTimer>
#include <algorithm>

#include "control_panel.hpp"
#include "detection_panel.hpp"
#include "log_panel.hpp"
#include "manual_panel.hpp"
#include "plots_panel.hpp"
#include "source_panel.hpp"
#include "top_view_panel.hpp"
#include "tuning_panel.hpp"

namespace ballplate::gui {
namespace {

// Below this width the window has one side column of panels, not two.
constexpr int kTwoColumnsFromPx = 1200;

QDockWidget* dock(QMainWindow* window, QWidget* panel, const QString& title, const QString& name,
                  Qt::DockWidgetArea area) {
    auto* d = new QDockWidget(title, window);
    d->setObjectName(name);  // QSettings keys the layout by object name
    // Tighter than the style's spacing, so each panel shows whole in a 1280 × 800 window.
    for (QLayout* layout : panel->findChildren<QLayout*>()) {
        layout->setSpacing(4);
        layout->setContentsMargins(4, 4, 4, 4);
    }
    // A panel may be squeezed below its natural size (a laptop screen) and scrolls instead.
    auto* scroll = new QScrollArea;
    scroll->setWidget(panel);
    scroll->setWidgetResizable(true);
    scroll->setFrameShape(QFrame::NoFrame);
    d->setWidget(scroll);
    window->addDockWidget(area, d);
    return d;
}

}  // namespace

void MainWindow::buildDocks() {
    dock(this, source_, tr("Source"), "source", Qt::LeftDockWidgetArea);
    dock(this, control_, tr("Control"), "control", Qt::LeftDockWidgetArea);
    dock(this, manual_, tr("Manual tilt"), "manual", Qt::LeftDockWidgetArea);
    dock(this, tuning_, tr("Tuning"), "tuning", Qt::LeftDockWidgetArea);
    QDockWidget* detectionDock =
        dock(this, detection_, tr("Ball detection"), "detection", Qt::RightDockWidgetArea);
    dock(this, topView_, tr("Top view"), "topview", Qt::RightDockWidgetArea);
    dock(this, topView_->takeSequenceControls(), tr("Sequence"), "sequence",
         Qt::LeftDockWidgetArea);
    connect(detectionDock, &QDockWidget::visibilityChanged, detection_,
            &DetectionPanel::setMaskWanted);
    dock(this, plots_, tr("Plots"), "plots", Qt::BottomDockWidgetArea);
    dock(this, log_, tr("Log"), "log", Qt::BottomDockWidgetArea);
    arrangeDocks();
}

void MainWindow::resetLayout() {
    arrangeDocks();
    sizeDocksForTheWindow();
}

void MainWindow::arrangeDocks() {
    const auto find = [this](const char* name) { return findChild<QDockWidget*>(name); };
    QDockWidget* source = find("source");
    QDockWidget* control = find("control");
    QDockWidget* sequence = find("sequence");
    QDockWidget* manual = find("manual");
    QDockWidget* tuning = find("tuning");
    QDockWidget* topView = find("topview");
    QDockWidget* detection = find("detection");
    QDockWidget* plots = find("plots");
    QDockWidget* log = find("log");
    const std::pair<QDockWidget*, Qt::DockWidgetArea> areas[] = {
        {control, Qt::LeftDockWidgetArea},    {sequence, Qt::LeftDockWidgetArea},
        {source, Qt::LeftDockWidgetArea},     {manual, Qt::LeftDockWidgetArea},
        {tuning, Qt::LeftDockWidgetArea},     {topView, Qt::RightDockWidgetArea},
        {detection, Qt::RightDockWidgetArea}, {plots, Qt::BottomDockWidgetArea},
        {log, Qt::BottomDockWidgetArea}};
    // Re-docking a shown window's panels grows it to their natural sizes: it keeps its own.
    const QSize keep = size();
    for (const auto& [d, area] : areas) {
        d->setFloating(false);
        removeDockWidget(d);
        addDockWidget(area, d);
        d->show();
    }
    // Each column is one group of tabs, so every panel has the column's whole height: on the
    // left Control (in front), Sequence (beside the top view it is clicked on), Manual tilt,
    // Tuning and Source; on the right the top view and the detection; plots and the log along
    // the bottom.
    tabifyDockWidget(control, sequence);
    tabifyDockWidget(sequence, manual);
    tabifyDockWidget(manual, tuning);
    tabifyDockWidget(tuning, source);
    control->raise();
    // A narrow window has one side column: the top view and the detection join its tabs.
    if (width() < kTwoColumnsFromPx) {
        tabifyDockWidget(tuning, topView);
        tabifyDockWidget(topView, detection);
        control->raise();
    } else {
        tabifyDockWidget(topView, detection);
        topView->raise();
    }
    tabifyDockWidget(plots, log);
    plots->raise();
    if (isVisible() && !isMaximized() && !isFullScreen())
        resize(keep);
    keepDockTabsWhole();
}

void MainWindow::sizeDocksForTheWindow() {
    // Side columns as wide as the panels' forms ask, the camera taking what is left, plots a
    // fifth of the height.
    const int width = std::max(1024, this->width());
    const int height = std::max(700, this->height());
    const int left = std::clamp(width * 34 / 100, 430, 520);
    const int right = std::clamp(width * 30 / 100, 330, 480);
    if (width < kTwoColumnsFromPx)
        resizeDocks({findChild<QDockWidget*>("control")}, {left}, Qt::Horizontal);
    else
        resizeDocks({findChild<QDockWidget*>("control"), findChild<QDockWidget*>("topview")},
                    {left, right}, Qt::Horizontal);
    resizeDocks({findChild<QDockWidget*>("plots")}, {std::clamp(height * 24 / 100, 185, 250)},
                Qt::Vertical);
}

void MainWindow::showEvent(QShowEvent* event) {
    QMainWindow::showEvent(event);
    // The first layout is made for the window as it first shows (one side column or two, and
    // their widths); a saved one is the operator's and stays as it was. Sizes are set once the
    // layout has taken the window's size.
    if (!layoutSized_ && !restoredLayout_) {
        arrangeDocks();
        QTimer::singleShot(0, this, &MainWindow::sizeDocksForTheWindow);
    }
    layoutSized_ = true;
}

void MainWindow::keepDockTabsWhole() {
    // Dock tabs scroll rather than cut their names to "So…/Man…".
    for (QTabBar* bar : findChildren<QTabBar*>()) {
        bar->setElideMode(Qt::ElideNone);
        bar->setUsesScrollButtons(true);
    }
}

}  // namespace ballplate::gui
