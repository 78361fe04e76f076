#pragma once

#include <QObject>

#include "loop_host.hpp"

class QAction;
class QActionGroup;
class QToolBar;

namespace ballplate::gui {

/// The one mode control, in the safety bar: Level, Manual, Balance, and Stopped or Alarm while a
/// stop is latched. It shows what the loop runs (its snapshot), never what was last asked for.
class ModeSelector : public QObject {
    Q_OBJECT
  public:
    /// Adds the selector's buttons to `bar`.
    ModeSelector(LoopHost& host, QToolBar& bar, QObject* parent = nullptr);

    /// The mode shown: "Level", "Manual", "Balance", "Stopped" or "Alarm".
    QString shown() const;
    /// Chooses a mode as a click on its button does ("Level", "Manual" or "Balance"); false if
    /// that button is disabled now (a stop is latched) or the name is none of them.
    bool choose(const QString& mode);

  private:
    void show(const SnapshotPtr& snapshot);

    LoopHost& host_;
    QActionGroup* group_ = nullptr;
    QAction* level_ = nullptr;
    QAction* manual_ = nullptr;
    QAction* balance_ = nullptr;
    QAction* latched_ = nullptr;  // Stopped or Alarm, shown only while latched
};

}  // namespace ballplate::gui
