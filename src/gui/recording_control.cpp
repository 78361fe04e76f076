#include "recording_control.hpp"

#include <QFileInfo>

#include "ballplate/common/event_log.hpp"

namespace ballplate::gui {

QString RecordingControl::start(const QString& csvPath, const QString& videoPath) {
    stop();
    const SnapshotPtr latest = host_.latest();
    const cv::Size frameSize = latest ? latest->frame.size() : cv::Size();
    // The twin's camera runs at 30 fps on its own clock; a real one at what it delivers.
    const double fps = !latest || latest->feedKind == pipeline::FeedKind::Twin || latest->fps <= 0
                           ? 30.0
                           : latest->fps;
    info_ = pipeline::recordingInfoNow(host_.rig(), rigFile_.toStdString(), host_.settings(),
                                       latest.get());
    info_.csvFile = QFileInfo(csvPath).fileName().toStdString();
    info_.videoFile = videoPath.isEmpty() ? "" : QFileInfo(videoPath).fileName().toStdString();
    infoPath_ = pipeline::recordingInfoPath(csvPath.toStdString());
    try {
        pipeline::saveRecordingInfo(infoPath_, info_);
        recorder_ = std::make_shared<pipeline::TelemetryRecorder>(
            csvPath.toStdString(), videoPath.toStdString(), fps, frameSize);
    } catch (const std::exception& e) {
        return QString::fromUtf8(e.what());
    }
    host_.service().setRecorder(recorder_);
    common::logEvent(common::LogLevel::Info, "recording",
                     "started " + csvPath.toStdString() +
                         (videoPath.isEmpty() ? "" : " and " + videoPath.toStdString()) +
                         " (info " + infoPath_ + ")");
    return {};
}

unsigned long long RecordingControl::stop() {
    if (!recorder_)
        return 0;
    host_.service().setRecorder(nullptr);
    recorder_->finish();  // complete on disk when this returns, even if the loop still holds it
    const auto dropped = recorder_->dropped();
    info_.stoppedAt = pipeline::localTimeNowIso();
    // Started before the loop's first frame: what the recorded ticks came from is known now.
    if (info_.sourceKind == "unknown") {
        const auto seen = pipeline::recordingInfoNow(host_.rig(), info_.rigFile, host_.settings(),
                                                     host_.latest().get());
        info_.sourceKind = seen.sourceKind;
        info_.sourceName = seen.sourceName;
        info_.firmwareVersion = seen.firmwareVersion;
        info_.calibration = seen.calibration;
        info_.levelReference = seen.levelReference;
    }
    info_.rows = recorder_->written();
    info_.dropped = dropped;
    recorder_.reset();
    try {
        pipeline::saveRecordingInfo(infoPath_, info_);
    } catch (const std::exception& e) {
        common::logEvent(common::LogLevel::Warning, "recording",
                         std::string("the info file was not completed: ") + e.what());
    }
    common::logEvent(dropped ? common::LogLevel::Warning : common::LogLevel::Info, "recording",
                     "stopped " + info_.csvFile + ": " + std::to_string(info_.rows) + " rows, " +
                         std::to_string(dropped) + " dropped");
    return dropped;
}

}  // namespace ballplate::gui
