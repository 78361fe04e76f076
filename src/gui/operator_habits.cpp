#include "operator_habits.hpp"

#include <QAbstractSlider>
#include <QAbstractSpinBox>
#include <QApplication>
#include <QComboBox>
#include <QScrollBar>
#include <QWheelEvent>

namespace ballplate::gui {

bool WheelGuard::eventFilter(QObject* watched, QEvent* event) {
    if (event->type() != QEvent::Wheel)
        return false;
    auto* widget = qobject_cast<QWidget*>(watched);
    if (!widget || widget->hasFocus())
        return false;
    // Unfocused: the input ignores it, and its parent (in the end the scroll area) gets it.
    if (QWidget* parent = widget->parentWidget())
        QApplication::sendEvent(parent, event);
    return true;
}

void guardOperatorInputs(QWidget* root) {
    auto* guard = new WheelGuard(root);
    for (auto* spin : root->findChildren<QAbstractSpinBox*>()) {
        spin->setKeyboardTracking(false);
        spin->setFocusPolicy(Qt::StrongFocus);
        spin->installEventFilter(guard);
    }
    for (auto* combo : root->findChildren<QComboBox*>()) {
        combo->setFocusPolicy(Qt::StrongFocus);
        combo->installEventFilter(guard);
    }
    for (auto* slider : root->findChildren<QAbstractSlider*>()) {
        if (qobject_cast<QScrollBar*>(slider))
            continue;  // a scroll bar is for the wheel
        slider->setFocusPolicy(Qt::StrongFocus);
        slider->installEventFilter(guard);
    }
}

}  // namespace ballplate::gui
