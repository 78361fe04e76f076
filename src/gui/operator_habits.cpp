#include "operator_habits.hpp"

#include <QAbstractSlider>
#include <QAbstractSpinBox>
#include <QApplication>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QKeyEvent>
#include <QLineEdit>
#include <QPointer>
#include <QScrollBar>
#include <QSpinBox>
#include <QTimer>
#include <QToolTip>
#include <QWheelEvent>

namespace ballplate::gui {
namespace {

// A number field's range and how it writes a number, whichever kind of spin box it is.
struct Range {
    double least, most;
    int decimals;
    QString prefix, suffix;
};

std::optional<Range> rangeOf(const QAbstractSpinBox& spin) {
    if (const auto* d = qobject_cast<const QDoubleSpinBox*>(&spin))
        return Range{d->minimum(), d->maximum(), d->decimals(), d->prefix(), d->suffix()};
    if (const auto* i = qobject_cast<const QSpinBox*>(&spin))
        return Range{double(i->minimum()), double(i->maximum()), 0, i->prefix(), i->suffix()};
    return std::nullopt;
}

// "9.5: the most is 9.0", or nothing when `value` is within the range.
QString cutNotice(const QAbstractSpinBox& spin, double value) {
    const std::optional<Range> range = rangeOf(spin);
    if (!range || (value >= range->least && value <= range->most))
        return {};
    const bool high = value > range->most;
    return QObject::tr("%1: the %2 is %3")
        .arg(QLocale().toString(value, 'g', 10))
        .arg(high ? QObject::tr("most") : QObject::tr("least"))
        .arg(QLocale().toString(high ? range->most : range->least, 'f', range->decimals));
}

void say(QAbstractSpinBox* spin, const QString& text) {
    QToolTip::showText(spin->mapToGlobal(QPoint(0, spin->height())), text, spin);
    emit OperatorNotices::instance().notice(text);
}

}  // namespace

OperatorNotices& OperatorNotices::instance() {
    static OperatorNotices notices;
    return notices;
}

std::optional<double> RangeReporter::typedValue(const QAbstractSpinBox& spin, const QString& text) {
    QString number = text;
    if (const std::optional<Range> range = rangeOf(spin)) {
        if (number.startsWith(range->prefix))
            number.remove(0, range->prefix.size());
        if (number.endsWith(range->suffix))
            number.chop(range->suffix.size());
    }
    bool ok = false;
    const double value = QLocale().toDouble(number.trimmed(), &ok);
    return ok ? std::optional(value) : std::nullopt;
}

bool RangeReporter::eventFilter(QObject* watched, QEvent* event) {
    auto* spin = qobject_cast<QAbstractSpinBox*>(watched);
    auto* edit = spin ? spin->findChild<QLineEdit*>() : nullptr;
    if (!edit)
        return false;
    if (event->type() == QEvent::FocusIn) {
        spin->setProperty("textOnEntry", spin->text());
        return false;
    }
    const bool keyPress = event->type() == QEvent::KeyPress;
    const auto* key = keyPress ? static_cast<QKeyEvent*>(event) : nullptr;
    const bool finishing = event->type() == QEvent::FocusOut ||
                           (key && (key->key() == Qt::Key_Return || key->key() == Qt::Key_Enter));
    if (key && !finishing && !key->text().isEmpty() && key->text().at(0).isPrint()) {
        // The text this key would make. A spin box refuses a key that takes it past its range
        // ("25" where 20 is the most would silently be "2"): the field shows the range's end
        // instead, to apply on Enter like any value, and says why.
        QString wouldBe = edit->text();
        const int from = edit->hasSelectedText() ? edit->selectionStart() : edit->cursorPosition();
        wouldBe.replace(from, edit->selectedText().size(), key->text());
        const QString before = edit->text();
        QPointer<QAbstractSpinBox> guarded(spin);
        QTimer::singleShot(0, spin, [guarded, edit, before, wouldBe] {
            if (!guarded || edit->text() != before)
                return;  // taken
            const auto value = typedValue(*guarded, wouldBe);
            const std::optional<Range> range = rangeOf(*guarded);
            if (!value || !range)
                return;
            const QString cut = cutNotice(*guarded, *value);
            if (cut.isEmpty())
                return;
            const double end = *value > range->most ? range->most : range->least;
            edit->setText(range->prefix + QLocale().toString(end, 'f', range->decimals) +
                          range->suffix);
            guarded->setProperty("cutNotice", cut);
            say(guarded, cut);
        });
        return false;
    }
    if (!finishing)
        return false;
    // What was typed, before the spin box corrects it to its range on Enter.
    const std::optional<double> typed = typedValue(*spin, edit->text());
    QString cut = typed ? cutNotice(*spin, *typed) : QString();
    if (cut.isEmpty())
        cut = spin->property("cutNotice").toString();
    spin->setProperty("cutNotice", QString());
    QPointer<QAbstractSpinBox> guarded(spin);
    QTimer::singleShot(0, spin, [guarded, cut] {
        if (!guarded)
            return;
        QStringList words;
        if (!cut.isEmpty())
            words << cut;
        if (guarded->text() != guarded->property("textOnEntry").toString())
            words << QObject::tr("applied: %1").arg(guarded->text());
        if (!words.isEmpty())
            say(guarded, words.join("; "));
        guarded->setProperty("textOnEntry", guarded->text());
    });
    return false;
}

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
    auto* reporter = new RangeReporter(root);
    for (auto* spin : root->findChildren<QAbstractSpinBox*>()) {
        spin->setKeyboardTracking(false);
        spin->setFocusPolicy(Qt::StrongFocus);
        spin->setCorrectionMode(QAbstractSpinBox::CorrectToNearestValue);
        spin->installEventFilter(guard);
        spin->installEventFilter(reporter);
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
