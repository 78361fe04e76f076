#pragma once

#include <QDialog>
#include <QString>

class QWidget;

namespace ballplate::gui {

// Dialogs that never block STOP. A Qt modal dialog blocks every other window, and the STOP
// button with it. These dialogs are modeless instead; while one is open, an application filter
// swallows the clicks, keys and wheel meant for our other windows (as modality would), except
// for the widgets exempted here (the STOP button) and Esc, which always reaches the stop.

/// Keeps `widget` (and what it holds) usable while a dialog of ours is open.
void exemptFromDialogs(QWidget* widget);
/// True while any dialog shown here is open.
bool dialogIsOpen();

/// exec() for `dialog` that leaves STOP live: shows it, waits until it finishes (or is
/// deleted), returns its result (Rejected if deleted).
int runDialog(QDialog& dialog);
/// open() for `dialog` that leaves STOP live: shows it and returns at once (for a box nobody
/// waits on; give it WA_DeleteOnClose to free it).
void showDialog(QDialog* dialog);

/// A file to open, chosen in Qt's own file dialog ("" if cancelled).
QString chooseFileToOpen(QWidget* parent, const QString& caption, const QString& startAt,
                         const QString& filter);
/// A file to write, chosen in Qt's own file dialog, overwriting confirmed ("" if cancelled).
QString chooseFileToSave(QWidget* parent, const QString& caption, const QString& startAt,
                         const QString& filter);
/// A folder, chosen in Qt's own file dialog ("" if cancelled).
QString chooseFolder(QWidget* parent, const QString& caption);
/// A line of text asked for in a dialog; `ok` says whether it was accepted.
QString askForText(QWidget* parent, const QString& caption, const QString& label,
                   const QString& text, bool* ok);
/// A warning box, shown without waiting for it.
void showWarning(QWidget* parent, const QString& title, const QString& text);
/// An information box, shown without waiting for it.
void showInformation(QWidget* parent, const QString& title, const QString& text);

}  // namespace ballplate::gui
