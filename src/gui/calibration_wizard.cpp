#include "calibration_wizard.hpp"

#include <QApplication>
#include <QCheckBox>
#include <QDate>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QPainter>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>
#include <filesystem>

#include "ballplate/config/data_paths.hpp"
#include "image_convert.hpp"
#include "image_view.hpp"
#include "live_stop_dialogs.hpp"
#include "user_files.hpp"

namespace ballplate::gui {
namespace {

// A page whose Next button waits for enough views.
class CapturePageWidget : public QWizardPage {
  public:
    explicit CapturePageWidget(const CalibrationWizard& wizard) : wizard_(wizard) {}
    bool isComplete() const override {
        return wizard_.session() && static_cast<int>(wizard_.session()->views().size()) >=
                                        CalibrationWizard::kMinimumViews;
    }
    void changed() { emit completeChanged(); }

  private:
    const CalibrationWizard& wizard_;
};

// A page whose Next button waits for a computed calibration.
class ResultPageWidget : public QWizardPage {
  public:
    explicit ResultPageWidget(const CalibrationWizard& wizard) : wizard_(wizard) {}
    bool isComplete() const override { return wizard_.result().has_value(); }
    void changed() { emit completeChanged(); }

  private:
    const CalibrationWizard& wizard_;
};

QString verdictText(vision::CaptureVerdict v) {
    switch (v) {
        case vision::CaptureVerdict::Kept:
            return QObject::tr("view kept");
        case vision::CaptureVerdict::NoBoard:
            return QObject::tr("no board in sight");
        case vision::CaptureVerdict::TooFewCorners:
            return QObject::tr("too few corners: show more of the board");
        case vision::CaptureVerdict::TooTilted:
            return QObject::tr("board too steep");
        case vision::CaptureVerdict::NotStill:
            return QObject::tr("hold the board still…");
        case vision::CaptureVerdict::TooSimilar:
            return QObject::tr("move the board somewhere new");
    }
    return {};
}

}  // namespace

CalibrationWizard::CalibrationWizard(LoopHost& host, QWidget* parent)
    : QWizard(parent), host_(host), settingsBefore_(host.settings()) {
    setWindowTitle(tr("Camera calibration"));
    resize(900, 620);
    setPage(BoardPage, makeBoardPage());
    setPage(CapturePage, makeCapturePage());
    setPage(ResultPage, makeResultPage());
    setPage(SavePage, makeSavePage());
    connect(&host_, &LoopHost::snapshotReady, this, &CalibrationWizard::showSnapshot);
    connect(this, &QWizard::currentIdChanged, this, [this](int id) {
        if (id != CapturePage)
            return;
        const bool handHeld = handHeld_->isChecked();
        host_.post([handHeld](pipeline::ControlLoop& loop) {
            if (auto* twin = loop.twinFeed())
                twin->setHandHeldBoard(handHeld);
        });
    });
    // Nothing may move the plate while the board is being filmed.
    host_.changeSettings([](pipeline::LoopSettings& s) {
        s.mode = pipeline::LoopMode::Level;
        s.manualTilt = {};
    });
}

CalibrationWizard::~CalibrationWizard() = default;

QWizardPage* CalibrationWizard::makeBoardPage() {
    auto* page = new QWizardPage;
    page->setTitle(tr("The calibration board"));
    page->setSubTitle(
        tr("The plate's own ChArUco board calibrates the camera. Print it at 100 % "
           "and glue it on something flat, or use the plate itself."));
    auto* layout = new QVBoxLayout(page);
    auto* about = new QLabel(QString::fromStdString(host_.assets().board.describe()));
    about->setWordWrap(true);
    layout->addWidget(about);
    auto* held = new QLabel(
        tr("While this wizard is open the controller is off and the plate is held level: take "
           "the ball off the plate. The controller comes back as it was when the wizard "
           "closes."));
    held->setObjectName("controllerOffNotice");
    held->setWordWrap(true);
    held->setStyleSheet("QLabel { color: #b71c1c; font-weight: bold; }");
    layout->addWidget(held);
    auto* exportButton = new QPushButton(tr("Export the board (PNG and SVG, true scale)…"));
    layout->addWidget(exportButton);
    connect(exportButton, &QPushButton::clicked, this, [this] {
        const QString dir = chooseFolder(this, tr("Export the board to"));
        if (dir.isEmpty())
            return;
        try {
            const auto files =
                vision::exportPlateSticker(host_.assets().board, dir.toStdString(), 300);
            showInformation(
                this, tr("Board exported"),
                tr("%1 and %2: print at 100 % and check that one square "
                   "measures %3 mm.")
                    .arg(QString::fromStdString(files.png), QString::fromStdString(files.svg))
                    .arg(host_.assets().board.squareM * 1000.0, 0, 'f', 0));
        } catch (const std::exception& e) {
            showWarning(this, tr("Not exported"), QString::fromUtf8(e.what()));
        }
    });
    handHeld_ =
        new QCheckBox(tr("On the twin: show a printed board moved by hand in front of the "
                         "camera"));
    const bool onTwin = host_.latest() && host_.latest()->feedKind == pipeline::FeedKind::Twin;
    handHeld_->setChecked(onTwin);
    handHeld_->setEnabled(onTwin);
    layout->addWidget(handHeld_);
    layout->addStretch();
    return page;
}

QWizardPage* CalibrationWizard::makeCapturePage() {
    auto* page = new CapturePageWidget(*this);
    page->setTitle(tr("Capture views"));
    page->setSubTitle(
        tr("Hold the board still in many places, tilted every way and at several "
           "distances. Views are kept automatically; fill the coverage map."));
    auto* layout = new QHBoxLayout(page);
    live_ = new ImageView;
    layout->addWidget(live_, 3);
    auto* side = new QVBoxLayout;
    coverage_ = new QLabel;
    coverage_->setFixedSize(240, 180);
    side->addWidget(coverage_);
    captureState_ = new QLabel(tr("waiting for frames…"));
    captureState_->setWordWrap(true);
    side->addWidget(captureState_);
    autoCapture_ = new QCheckBox(tr("Capture automatically"));
    autoCapture_->setChecked(true);
    side->addWidget(autoCapture_);
    auto* now = new QPushButton(tr("Capture now"));
    side->addWidget(now);
    side->addStretch();
    layout->addLayout(side, 1);
    connect(now, &QPushButton::clicked, this, &CalibrationWizard::captureNow);
    return page;
}

QWizardPage* CalibrationWizard::makeResultPage() {
    auto* page = new ResultPageWidget(*this);
    page->setTitle(tr("Result"));
    page->setSubTitle(
        tr("Each view's reprojection error. Drop a view that is much worse than "
           "the rest, then compute again."));
    auto* layout = new QVBoxLayout(page);
    resultText_ = new QLabel;
    resultText_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    layout->addWidget(resultText_);
    views_ = new QTableWidget(0, 2);
    views_->setHorizontalHeaderLabels({tr("view"), tr("error (px)")});
    views_->horizontalHeader()->setStretchLastSection(true);
    views_->verticalHeader()->hide();
    layout->addWidget(views_);
    auto* buttons = new QHBoxLayout;
    auto* removeButton = new QPushButton(tr("Remove the worst view"));
    auto* computeButton = new QPushButton(tr("Compute again"));
    buttons->addWidget(removeButton);
    buttons->addWidget(computeButton);
    layout->addLayout(buttons);
    connect(removeButton, &QPushButton::clicked, this, &CalibrationWizard::removeWorst);
    connect(computeButton, &QPushButton::clicked, this, &CalibrationWizard::compute);
    connect(this, &QWizard::currentIdChanged, this, [this](int id) {
        if (id == ResultPage)
            compute();
    });
    return page;
}

QWizardPage* CalibrationWizard::makeSavePage() {
    auto* page = new QWizardPage;
    page->setTitle(tr("Save"));
    page->setSubTitle(tr("Saved as OpenCV YAML, and used by the running pipeline if you wish."));
    auto* layout = new QVBoxLayout(page);
    auto* row = new QHBoxLayout;
    savePath_ = new QLineEdit(
        proposedUserFile("calib", "camera_" + QDate::currentDate().toString("yyyyMMdd") + ".yml"));
    auto* browse = new QPushButton(tr("Browse…"));
    row->addWidget(savePath_);
    row->addWidget(browse);
    layout->addLayout(row);
    useNow_ = new QCheckBox(tr("Load it into the running pipeline"));
    useNow_->setChecked(true);
    layout->addWidget(useNow_);
    layout->addStretch();
    connect(browse, &QPushButton::clicked, this, [this] {
        const QString file =
            chooseFileToSave(this, tr("Save calibration"), savePath_->text(), tr("YAML (*.yml)"));
        if (!file.isEmpty())
            savePath_->setText(file);
    });
    return page;
}

QString CalibrationWizard::savePath() const {
    return savePath_->text();
}

void CalibrationWizard::setSavePath(const QString& path) {
    savePath_->setText(path);
}

void CalibrationWizard::showSnapshot(const SnapshotPtr& s) {
    if (currentId() != CapturePage || s->frame.empty() || s->tick == lastTick_)
        return;
    lastTick_ = s->tick;
    lastFrame_ = s;
    live_->setImage(toQImage(s->frame, live_->size() * devicePixelRatioF()),
                    QSize(s->frame.cols, s->frame.rows));
    if (!session_)  // the first frame says the image size
        session_ =
            std::make_unique<vision::CalibrationSession>(host_.assets().board, s->frame.size());
    if (autoCapture_->isChecked())
        report(session_->offer(s->frame));
}

void CalibrationWizard::captureNow() {
    if (lastFrame_)  // a frame shown means a session started
        report(session_->add(lastFrame_->frame));
}

void CalibrationWizard::report(vision::CaptureVerdict verdict) {
    captureState_->setText(
        tr("%1 views kept — %2").arg(session_->views().size()).arg(verdictText(verdict)));
    if (verdict == vision::CaptureVerdict::Kept)
        showCoverage();
}

void CalibrationWizard::showCoverage() {
    static_cast<CapturePageWidget*>(page(CapturePage))->changed();
    if (!session_)
        return;
    const cv::Mat cells = session_->coverage();
    QImage image(coverage_->size(), QImage::Format_RGB888);
    image.fill(QColor(30, 30, 30));
    QPainter p(&image);
    const double w = image.width() / double(cells.cols), h = image.height() / double(cells.rows);
    for (int r = 0; r < cells.rows; ++r) {
        for (int c = 0; c < cells.cols; ++c) {
            const int count = cells.at<int>(r, c);
            const int green = std::min(255, 40 + count * 12);
            p.fillRect(QRectF(c * w + 1, r * h + 1, w - 2, h - 2),
                       count ? QColor(30, green, 60) : QColor(70, 30, 30));
        }
    }
    p.end();
    coverage_->setPixmap(QPixmap::fromImage(image));
}

void CalibrationWizard::compute() {
    result_.reset();
    if (session_) {
        QApplication::setOverrideCursor(Qt::WaitCursor);
        result_ = session_->calibrate();
        QApplication::restoreOverrideCursor();
    }
    showResult();
}

void CalibrationWizard::removeWorst() {
    if (!session_ || !session_->worstView())
        return;
    session_->removeView(*session_->worstView());
    compute();
}

void CalibrationWizard::showResult() {
    static_cast<ResultPageWidget*>(page(ResultPage))->changed();
    views_->setRowCount(0);
    if (!result_) {
        resultText_->setText(tr("Not enough usable views to compute (at least 4)."));
        return;
    }
    const auto& k = result_->cameraMatrix;
    resultText_->setText(
        tr("RMS %1 px over %2 views\nfx %3  fy %4  cx %5  cy %6  (pixels, %7 × %8)")
            .arg(result_->reprojectionErrorPx.value_or(0.0), 0, 'f', 3)
            .arg(session_->views().size())
            .arg(k(0, 0), 0, 'f', 1)
            .arg(k(1, 1), 0, 'f', 1)
            .arg(k(0, 2), 0, 'f', 1)
            .arg(k(1, 2), 0, 'f', 1)
            .arg(result_->imageSize.width)
            .arg(result_->imageSize.height));
    const auto& views = session_->views();
    views_->setRowCount(static_cast<int>(views.size()));
    for (std::size_t i = 0; i < views.size(); ++i) {
        views_->setItem(static_cast<int>(i), 0, new QTableWidgetItem(QString::number(i + 1)));
        auto* error = new QTableWidgetItem(QString::number(views[i].errorPx, 'f', 3));
        if (session_->worstView() == i)
            error->setForeground(Qt::red);
        views_->setItem(static_cast<int>(i), 1, error);
    }
}

bool CalibrationWizard::save() {
    if (!result_)
        return false;
    try {
        vision::saveCameraCalibration(savePath_->text().toStdString(), *result_);
    } catch (const std::exception& e) {
        showWarning(this, tr("Not saved"), QString::fromUtf8(e.what()));
        return false;
    }
    if (useNow_->isChecked()) {
        const vision::CameraCalibration calibration = *result_;
        host_.post(
            [calibration](pipeline::ControlLoop& loop) { loop.setCalibration(calibration); });
        emit calibrationInUse(savePath_->text());
    }
    return true;
}

void CalibrationWizard::done(int result) {
    if (result == QDialog::Accepted && !save())
        return;  // stay open: the operator can fix the path
    // The pose tracked last was the board in hand: without forgetting it, the loop would
    // track the plate from there (and its speed gate would hold the wrong pose a moment).
    host_.post([](pipeline::ControlLoop& loop) {
        if (auto* twin = loop.twinFeed()) {
            twin->setHandHeldBoard(false);
            loop.resetVision();
        }
    });
    host_.replaceSettings(settingsBefore_);
    QWizard::done(result);
}

}  // namespace ballplate::gui
