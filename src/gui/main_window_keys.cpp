#include "main_window.hpp"

// MainWindow: the safety bar (STOP, the modes, the fault banner) and the keys that stop.

#include <QApplication>
#include <QComboBox>
#include <QKeyEvent>
#include <QLineEdit>
#include <QMenu>
#include <QPlainTextEdit>
#include <QTextEdit>
#include <QToolBar>
#include <QToolButton>

#include "ballplate/safety/supervisor.hpp"

#include "live_stop_dialogs.hpp"
#include "mode_selector.hpp"

namespace ballplate::gui {

void MainWindow::buildSafetyBar() {
    auto* bar = new QToolBar(tr("Safety"), this);
    bar->setObjectName("safety");
    bar->setMovable(false);
    bar->setFloatable(false);
    bar->toggleViewAction()->setVisible(false);  // it cannot be hidden
    addToolBar(Qt::TopToolBarArea, bar);
    stopAction_ = new QAction(tr("STOP"), this);
    stopAction_->setObjectName("stopAction");
    stopAction_->setToolTip(
        tr("Stop the plate now: level, controller off. Esc always; Space unless a text field "
           "has the focus or a dialog is in front"));
    stopAction_->setShortcuts({QKeySequence(Qt::Key_Escape), QKeySequence(Qt::Key_Space)});
    stopAction_->setShortcutContext(Qt::ApplicationShortcut);
    connect(stopAction_, &QAction::triggered, this, &MainWindow::emergencyStop);
    bar->addAction(stopAction_);
    if (auto* button = qobject_cast<QToolButton*>(bar->widgetForAction(stopAction_))) {
        button->setObjectName("stopButton");
        button->setFocusPolicy(Qt::NoFocus);
        exemptFromDialogs(button);  // a click on it stops the plate while any dialog is open
        button->setMinimumSize(110, 40);
        button->setStyleSheet(
            "QToolButton { background: #c62828; color: white; font-weight: bold; font-size: 16px;"
            " border-radius: 4px; padding: 4px 14px; }"
            "QToolButton:pressed { background: #8e0000; }");
    }
    bar->addSeparator();
    modes_ = new ModeSelector(*host_, *bar, this);
    bar->addSeparator();
    faultBanner_ = new QLabel;
    faultBanner_->setObjectName("faultBanner");
    faultBanner_->setStyleSheet(
        "QLabel { background: #b71c1c; color: white; font-weight: bold; padding: 6px 10px; }");
    faultBanner_->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Preferred);
    faultBanner_->setWordWrap(true);
    // A toolbar shows its widgets by their actions' visibility, not the widgets' own.
    faultAction_ = bar->addWidget(faultBanner_);
    clearAction_ = bar->addAction(tr("Clear"), this, [this] { host_->clearFault(); });
    clearAction_->setObjectName("clearFaultAction");
    clearAction_->setToolTip(
        tr("Acknowledge: clears the stop and the firmware's alarm; the plate stays level until "
           "you choose Balance or Manual again"));
    faultAction_->setVisible(false);
    clearAction_->setVisible(false);
}

void MainWindow::emergencyStop() {
    const std::string failures = safety::describeStopFailures(host_->stopEveryRig());
    if (!failures.empty()) {
        tell(tr("STOP did not reach every rig: %1").arg(QString::fromStdString(failures)), true);
        return;
    }
    tell(tr("STOP: the plate is levelled and the controller is off"), false);
}

bool MainWindow::eventFilter(QObject* watched, QEvent* event) {
    const bool key = event->type() == QEvent::KeyPress || event->type() == QEvent::ShortcutOverride;
    if (!key || closed_)
        return QMainWindow::eventFilter(watched, event);
    auto* keyEvent = static_cast<QKeyEvent*>(event);
    const bool plain = (keyEvent->modifiers() & ~Qt::KeypadModifier) == Qt::NoModifier;
    const bool escape = plain && keyEvent->key() == Qt::Key_Escape;
    const bool space = plain && keyEvent->key() == Qt::Key_Space;
    auto* widget = qobject_cast<QWidget*>(watched);
    if (!(escape || space) || !widget || !isOurs(widget))
        return QMainWindow::eventFilter(watched, event);
    // The rule (STOP's tooltip and Help → Keys say it): Esc always stops; Space stops unless
    // a text field has the focus (it types) or a dialog is in front (it presses the button).
    if (space && (isTextEntry(QApplication::focusWidget()) || widget->window() != this))
        return QMainWindow::eventFilter(watched, event);
    if (event->type() == QEvent::ShortcutOverride) {
        event->accept();  // deliver it as a key press, which the next branch takes
        return true;
    }
    if (!keyEvent->isAutoRepeat())
        stopAction_->trigger();
    // An open menu closes as well; a dialog stays open (its Cancel is a click away).
    return !qobject_cast<QMenu*>(widget->window());
}

bool MainWindow::isOurs(const QWidget* widget) const {
    // This window, its menus and its dialogs (the wizard, message boxes, file dialogs), not
    // another application's.
    for (const QWidget* w = widget; w; w = w->parentWidget()) {
        if (w == this)
            return true;
    }
    return false;
}

bool MainWindow::isTextEntry(const QWidget* widget) {
    if (qobject_cast<const QLineEdit*>(widget) || qobject_cast<const QTextEdit*>(widget) ||
        qobject_cast<const QPlainTextEdit*>(widget))
        return true;
    const auto* combo = qobject_cast<const QComboBox*>(widget);
    return combo && combo->isEditable();
}

}  // namespace ballplate::gui
