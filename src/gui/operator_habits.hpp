#pragma once

#include <QObject>
#include <QWidget>

namespace ballplate::gui {

/// Makes every input under `root` that reaches the loop behave as operators expect: spin boxes
/// apply on Enter or focus-out (never per keystroke), and no spin box, combo box or slider
/// changes on a mouse wheel unless it has the focus (the wheel scrolls the panel instead).
void guardOperatorInputs(QWidget* root);

/// Sends wheel events past an input without focus, to whatever is under it (the scroll area).
class WheelGuard : public QObject {
    Q_OBJECT
  public:
    using QObject::QObject;

  protected:
    bool eventFilter(QObject* watched, QEvent* event) override;
};

}  // namespace ballplate::gui
