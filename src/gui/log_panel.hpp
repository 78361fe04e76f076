#pragma once

#include <QLoggingCategory>
#include <QStringList>
#include <QWidget>
#include <deque>
#include <mutex>

#include "ballplate/common/event_log.hpp"

class QComboBox;
class QPlainTextEdit;
class QTimer;

Q_DECLARE_LOGGING_CATEGORY(lcWindow)

namespace ballplate::gui {

/// Sends Qt's own messages (qCInfo, qWarning, …) to the core's event log as well, under their
/// category's name, and keeps Qt's default output for them.
void bridgeQtMessagesToEventLog();

/// The Log panel: the session's events (stops, faults, connects, settings written, …) as they
/// come, newest at the bottom, filtered by level; the session file's path beside them.
class LogPanel : public QWidget {
    Q_OBJECT
  public:
    explicit LogPanel(QWidget* parent = nullptr);
    ~LogPanel() override;

    /// The lines shown now.
    QString text() const;

  private:
    void drain();
    void refill();
    bool shown(common::LogLevel level) const;

    QComboBox* level_ = nullptr;
    QPlainTextEdit* view_ = nullptr;
    QTimer* timer_ = nullptr;
    int listener_ = 0;
    std::mutex mutex_;
    std::deque<common::LogEvent> arrived_;  // from any thread, drained on the GUI's
};

}  // namespace ballplate::gui
