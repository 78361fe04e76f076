#pragma once

#include <QString>
#include <memory>

#include "ballplate/pipeline/recording_info.hpp"
#include "ballplate/pipeline/telemetry_recorder.hpp"
#include "loop_host.hpp"

namespace ballplate::gui {

/// Starts and stops the loop's telemetry (and raw video) recording, with its info file beside
/// it saying what it came from (pipeline::RecordingInfo).
class RecordingControl {
  public:
    /// Records what `host` runs; `rigFile` is where its rig came from, for the info file.
    RecordingControl(LoopHost& host, QString rigFile) : host_(host), rigFile_(std::move(rigFile)) {}
    ~RecordingControl() { stop(); }

    /// Records every tick to `csvPath` (and the frames to `videoPath` unless empty) and writes
    /// the info beside the CSV; returns why not, or an empty string.
    QString start(const QString& csvPath, const QString& videoPath);
    /// Stops, writes what is queued and completes the info file; returns the ticks the writer
    /// had to drop.
    unsigned long long stop();
    bool active() const { return recorder_ != nullptr; }

  private:
    LoopHost& host_;
    QString rigFile_;
    std::shared_ptr<pipeline::TelemetryRecorder> recorder_;
    pipeline::RecordingInfo info_;
    std::string infoPath_;
};

}  // namespace ballplate::gui
