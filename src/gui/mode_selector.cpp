#include "mode_selector.hpp"

#include <QActionGroup>
#include <QToolBar>
#include <QToolButton>

namespace ballplate::gui {

ModeSelector::ModeSelector(LoopHost& host, QToolBar& bar, QObject* parent)
    : QObject(parent), host_(host), group_(new QActionGroup(this)) {
    const auto add = [&](const QString& text, const QString& name, const QString& tip) {
        auto* action = new QAction(text, group_);
        action->setObjectName(name);
        action->setCheckable(true);
        action->setToolTip(tip);
        bar.addAction(action);
        if (auto* button = qobject_cast<QToolButton*>(bar.widgetForAction(action)))
            button->setFocusPolicy(Qt::NoFocus);  // Space stays the stop key, not a click
        return action;
    };
    level_ = add(tr("Level"), "modeLevel", tr("Hold the plate level, controller off"));
    manual_ = add(tr("Manual"), "modeManual",
                  tr("Tilt the plate by hand (the Manual tilt panel), controller off"));
    balance_ = add(tr("Balance"), "modeBalance", tr("The controller holds the ball on target"));
    latched_ = add(tr("Stopped"), "modeLatched",
                   tr("A stop is latched: the plate is level until you Clear it"));
    latched_->setEnabled(false);
    latched_->setVisible(false);
    connect(level_, &QAction::triggered, this, [this] { choose("Level"); });
    connect(manual_, &QAction::triggered, this, [this] { choose("Manual"); });
    connect(balance_, &QAction::triggered, this, [this] { choose("Balance"); });
    connect(&host_, &LoopHost::snapshotReady, this, &ModeSelector::show);
    level_->setChecked(true);
}

QString ModeSelector::shown() const {
    const QAction* checked = group_->checkedAction();
    return checked ? checked->text() : QString();
}

bool ModeSelector::choose(const QString& mode) {
    QAction* action = mode == "Level"     ? level_
                      : mode == "Manual"  ? manual_
                      : mode == "Balance" ? balance_
                                          : nullptr;
    if (!action || !action->isEnabled())
        return false;
    const pipeline::LoopMode chosen = action == level_    ? pipeline::LoopMode::Level
                                      : action == manual_ ? pipeline::LoopMode::Manual
                                                          : pipeline::LoopMode::Balance;
    // Manual starts from level; the Manual tilt panel jogs from there.
    if (!host_.chooseMode(chosen).isEmpty())
        return false;
    action->setChecked(true);
    return true;
}

void ModeSelector::show(const SnapshotPtr& s) {
    const bool alarm = s->link.alarm != 0 || s->arming == safety::Arming::Alarm;
    const bool latched = alarm || s->arming == safety::Arming::Stopped;
    latched_->setText(alarm ? tr("Alarm") : tr("Stopped"));
    latched_->setVisible(latched);
    for (QAction* action : {level_, manual_, balance_}) {
        action->setEnabled(!latched);
        action->setToolTip(latched ? tr("Clear the stop first (Clear, beside the banner)")
                                   : QString());
    }
    if (!latched) {
        level_->setToolTip(s->arming == safety::Arming::Disarmed && !s->armingReason.empty()
                               ? tr("Held level: %1").arg(QString::fromStdString(s->armingReason))
                               : tr("Hold the plate level, controller off"));
        manual_->setToolTip(tr("Tilt the plate by hand (the Manual tilt panel), controller off"));
        balance_->setToolTip(tr("The controller holds the ball on target"));
    }
    // What runs, not what was asked: a plate held level (after a connect, or a real rig without
    // a live camera) shows Level whatever the settings say.
    QAction* running = latched                                  ? latched_
                       : s->mode == pipeline::LoopMode::Balance ? balance_
                       : s->mode == pipeline::LoopMode::Manual  ? manual_
                                                                : level_;
    running->setChecked(true);
}

}  // namespace ballplate::gui
