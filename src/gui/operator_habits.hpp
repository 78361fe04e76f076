#pragma once

#include <QObject>
#include <QWidget>
#include <optional>

class QAbstractSpinBox;

namespace ballplate::gui {

/// Makes every input under `root` that reaches the loop behave as operators expect: spin boxes
/// apply on Enter or focus-out (never per keystroke), say when a value typed was cut to their
/// range and acknowledge a value applied (OperatorNotices), and no spin box, combo box or slider
/// changes on a mouse wheel unless it has the focus (the wheel scrolls the panel instead).
void guardOperatorInputs(QWidget* root);

/// Where the inputs' words to the operator go ("9.5: the most is 9.0", "applied: 2.500"); the
/// window shows them in its status bar.
class OperatorNotices : public QObject {
    Q_OBJECT
  public:
    static OperatorNotices& instance();

  signals:
    void notice(QString text);
};

/// Watches a spin box: a value typed beyond its range (a keystroke refused, or a value corrected
/// on Enter) is said with the range's end, and a changed value applied is acknowledged.
class RangeReporter : public QObject {
    Q_OBJECT
  public:
    using QObject::QObject;
    /// What `text`, typed into `spin`, is as a number, if it is one (prefix and suffix aside).
    static std::optional<double> typedValue(const QAbstractSpinBox& spin, const QString& text);

  protected:
    bool eventFilter(QObject* watched, QEvent* event) override;
};

/// Sends wheel events past an input without focus, to whatever is under it (the scroll area).
class WheelGuard : public QObject {
    Q_OBJECT
  public:
    using QObject::QObject;

  protected:
    bool eventFilter(QObject* watched, QEvent* event) override;
};

}  // namespace ballplate::gui
