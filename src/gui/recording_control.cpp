#include "recording_control.hpp"

namespace ballplate::gui {

QString RecordingControl::start(const QString& csvPath, const QString& videoPath) {
    stop();
    const SnapshotPtr latest = host_.latest();
    const cv::Size frameSize = latest ? latest->frame.size() : cv::Size();
    // The twin's camera runs at 30 fps on its own clock; a real one at what it delivers.
    const double fps = !latest || latest->feedKind == pipeline::FeedKind::Twin || latest->fps <= 0
                           ? 30.0
                           : latest->fps;
    try {
        recorder_ = std::make_shared<pipeline::TelemetryRecorder>(
            csvPath.toStdString(), videoPath.toStdString(), fps, frameSize);
    } catch (const std::exception& e) {
        return QString::fromUtf8(e.what());
    }
    host_.service().setRecorder(recorder_);
    return {};
}

unsigned long long RecordingControl::stop() {
    if (!recorder_)
        return 0;
    host_.service().setRecorder(nullptr);
    recorder_->finish();  // complete on disk when this returns, even if the loop still holds it
    const auto dropped = recorder_->dropped();
    recorder_.reset();
    return dropped;
}

}  // namespace ballplate::gui
