#pragma once

#include <QString>
#include <memory>

#include "ballplate/pipeline/telemetry_recorder.hpp"
#include "loop_host.hpp"

namespace ballplate::gui {

/// Starts and stops the loop's telemetry (and raw video) recording.
class RecordingControl {
  public:
    explicit RecordingControl(LoopHost& host) : host_(host) {}
    ~RecordingControl() { stop(); }

    /// Records every tick to `csvPath` (and the frames to `videoPath` unless empty); returns
    /// why not, or an empty string.
    QString start(const QString& csvPath, const QString& videoPath);
    /// Stops, writes what is queued; returns the ticks the writer had to drop.
    unsigned long long stop();
    bool active() const { return recorder_ != nullptr; }

  private:
    LoopHost& host_;
    std::shared_ptr<pipeline::TelemetryRecorder> recorder_;
};

}  // namespace ballplate::gui
