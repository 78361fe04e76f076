#include "live_stop_dialogs.hpp"

#include <QApplication>
#include <QEvent>
#include <QEventLoop>
#include <QFileDialog>
#include <QFileInfo>
#include <QInputDialog>
#include <QKeyEvent>
#include <QMessageBox>
#include <QPointer>
#include <QWidget>
#include <algorithm>
#include <memory>
#include <vector>

namespace ballplate::gui {
namespace {

// The application filter that stands in for modality while a dialog of ours is open.
class DialogGate : public QObject {
  public:
    static DialogGate& instance() {
        static auto* gate = [] {
            auto* g = new DialogGate;
            qApp->installEventFilter(g);
            return g;
        }();
        return *gate;
    }

    void exempt(QWidget* widget) { exempt_.push_back(widget); }
    void opened(QDialog* dialog) { open_.push_back(dialog); }
    void closed(QDialog* dialog) {
        open_.erase(std::remove_if(open_.begin(), open_.end(),
                                   [&](const QPointer<QDialog>& d) { return !d || d == dialog; }),
                    open_.end());
    }
    bool anyOpen() {
        closed(nullptr);  // forget deleted ones
        return !open_.empty();
    }

  protected:
    bool eventFilter(QObject* watched, QEvent* event) override {
        if (!isInput(event->type()) || !anyOpen())
            return false;
        auto* widget = qobject_cast<QWidget*>(watched);
        if (!widget || passes(widget, event))
            return false;
        if (event->type() == QEvent::Close)
            event->ignore();  // a window behind the dialog does not close under it
        return true;
    }

  private:
    static bool isInput(QEvent::Type type) {
        switch (type) {
            case QEvent::MouseButtonPress:
            case QEvent::MouseButtonRelease:
            case QEvent::MouseButtonDblClick:
            case QEvent::Wheel:
            case QEvent::KeyPress:
            case QEvent::KeyRelease:
            case QEvent::ShortcutOverride:
            case QEvent::ContextMenu:
            case QEvent::Close:
                return true;
            default:
                return false;
        }
    }

    static bool within(const QWidget* widget, const QWidget* ancestor) {
        for (const QWidget* w = widget; w; w = w->parentWidget()) {
            if (w == ancestor)
                return true;
        }
        return false;
    }

    bool passes(const QWidget* widget, const QEvent* event) const {
        if (event->type() == QEvent::KeyPress || event->type() == QEvent::ShortcutOverride ||
            event->type() == QEvent::KeyRelease) {
            if (static_cast<const QKeyEvent*>(event)->key() == Qt::Key_Escape)
                return true;  // Esc always reaches the stop
        }
        // The dialogs themselves, with their popups and their own message boxes.
        for (const auto& dialog : open_) {
            if (dialog && within(widget, dialog))
                return true;
        }
        for (const auto& exempt : exempt_) {
            if (exempt && within(widget, exempt) && event->type() != QEvent::Close)
                return true;
        }
        return false;
    }

    std::vector<QPointer<QDialog>> open_;
    std::vector<QPointer<QWidget>> exempt_;
};

void prepare(QDialog* dialog) {
    dialog->setWindowModality(Qt::NonModal);
    DialogGate::instance().opened(dialog);
    QObject::connect(dialog, &QDialog::finished, dialog,
                     [dialog] { DialogGate::instance().closed(dialog); });
}

QString chosenFile(QFileDialog& dialog) {
    if (runDialog(dialog) != QDialog::Accepted || dialog.selectedFiles().isEmpty())
        return {};
    return dialog.selectedFiles().first();
}

QFileDialog* fileDialog(QWidget* parent, const QString& caption, const QString& startAt,
                        const QString& filter) {
    auto* dialog = new QFileDialog(parent, caption, startAt, filter);
    dialog->setOption(QFileDialog::DontUseNativeDialog);  // ours, so keys and the gate reach it
    return dialog;
}

}  // namespace

void exemptFromDialogs(QWidget* widget) {
    DialogGate::instance().exempt(widget);
}

bool dialogIsOpen() {
    return DialogGate::instance().anyOpen();
}

int runDialog(QDialog& dialog) {
    QPointer<QDialog> guarded(&dialog);
    prepare(&dialog);
    QEventLoop wait;
    QObject::connect(&dialog, &QDialog::finished, &wait, &QEventLoop::quit);
    QObject::connect(&dialog, &QObject::destroyed, &wait, &QEventLoop::quit);
    dialog.show();
    dialog.raise();
    dialog.activateWindow();
    wait.exec(QEventLoop::DialogExec);
    return guarded ? guarded->result() : QDialog::Rejected;  // finished() took it off the gate
}

void showDialog(QDialog* dialog) {
    prepare(dialog);
    dialog->show();
    dialog->raise();
    dialog->activateWindow();
}

QString chooseFileToOpen(QWidget* parent, const QString& caption, const QString& startAt,
                         const QString& filter) {
    std::unique_ptr<QFileDialog> dialog(fileDialog(parent, caption, startAt, filter));
    dialog->setAcceptMode(QFileDialog::AcceptOpen);
    dialog->setFileMode(QFileDialog::ExistingFile);
    return chosenFile(*dialog);
}

QString chooseFileToSave(QWidget* parent, const QString& caption, const QString& startAt,
                         const QString& filter) {
    std::unique_ptr<QFileDialog> dialog(fileDialog(parent, caption, startAt, filter));
    dialog->setAcceptMode(QFileDialog::AcceptSave);
    dialog->setFileMode(QFileDialog::AnyFile);
    // Its own overwrite question is a modal box, which would block STOP: ask here instead.
    dialog->setOption(QFileDialog::DontConfirmOverwrite);
    for (;;) {
        const QString file = chosenFile(*dialog);
        if (file.isEmpty() || !QFileInfo::exists(file))
            return file;
        QMessageBox replace(QMessageBox::Question, caption,
                            QObject::tr("%1 exists. Replace it?").arg(file),
                            QMessageBox::Yes | QMessageBox::No, parent);
        replace.setDefaultButton(QMessageBox::No);
        if (runDialog(replace) == QMessageBox::Yes)
            return file;
    }
}

QString chooseFolder(QWidget* parent, const QString& caption) {
    std::unique_ptr<QFileDialog> dialog(fileDialog(parent, caption, {}, {}));
    dialog->setFileMode(QFileDialog::Directory);
    dialog->setOption(QFileDialog::ShowDirsOnly);
    return chosenFile(*dialog);
}

QString askForText(QWidget* parent, const QString& caption, const QString& label,
                   const QString& text, bool* ok) {
    QInputDialog dialog(parent);
    dialog.setWindowTitle(caption);
    dialog.setLabelText(label);
    dialog.setTextValue(text);
    const bool accepted = runDialog(dialog) == QDialog::Accepted;
    if (ok)
        *ok = accepted;
    return accepted ? dialog.textValue() : QString();
}

void showWarning(QWidget* parent, const QString& title, const QString& text) {
    auto* box = new QMessageBox(QMessageBox::Warning, title, text, QMessageBox::Ok, parent);
    box->setAttribute(Qt::WA_DeleteOnClose);
    showDialog(box);
}

void showInformation(QWidget* parent, const QString& title, const QString& text) {
    auto* box = new QMessageBox(QMessageBox::Information, title, text, QMessageBox::Ok, parent);
    box->setAttribute(Qt::WA_DeleteOnClose);
    showDialog(box);
}

}  // namespace ballplate::gui
