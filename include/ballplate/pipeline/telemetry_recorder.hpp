#pragma once

#include <condition_variable>
#include <deque>
#include <fstream>
#include <mutex>
#include <opencv2/videoio.hpp>
#include <string>
#include <thread>

#include "ballplate/pipeline/loop_snapshot.hpp"

namespace ballplate::pipeline {

/// Records every tick of the loop to CSV (time, ball, setpoint, tilt, servo pulses, stage
/// timings) and optionally the raw camera frames to a video. record() only queues; a thread of
/// its own writes, so a slow disk never stalls the loop (a full queue drops and counts).
class TelemetryRecorder {
  public:
    /// Opens `csvPath` (and `videoPath` unless empty: MJPG frames of `frameSize` at `fps`);
    /// throws config::ConfigError if either cannot be created. With `frameSize` empty (no
    /// frame seen yet) the video is opened at the first frame's size (videoProblem() says if
    /// that failed).
    TelemetryRecorder(const std::string& csvPath, const std::string& videoPath, double fps,
                      const cv::Size& frameSize);
    /// Finishes (see finish()).
    ~TelemetryRecorder();

    /// Queues one tick (called on the loop's thread); ignored once finished.
    void record(const LoopSnapshot& snapshot);
    /// Stops taking ticks, writes everything queued and closes the files; returns when they
    /// are complete on disk. Safe while the loop is inside record().
    void finish();
    /// Rows and frames dropped because the writer fell behind.
    unsigned long long dropped() const;
    /// Rows written so far.
    unsigned long long written() const;
    /// Why the video could not be written, empty if it could (or none was asked for).
    std::string videoProblem() const;

    /// The CSV header line (without newline).
    static std::string header();

  private:
    struct Entry {
        std::string row;
        cv::Mat frame;
    };
    void writeLoop();
    void stopAfterFailure(const std::string& why);

    std::ofstream csv_;
    cv::VideoWriter video_;  // the writer thread's, once opened
    cv::Size frameSize_;
    std::string videoPath_;
    double fps_ = 30.0;
    std::string videoProblem_;
    mutable std::mutex mutex_;
    std::mutex finishMutex_;  // one finish() joins the writer, a second one waits for it
    std::condition_variable wake_;
    std::deque<Entry> queue_;
    bool stop_ = false;
    unsigned long long dropped_ = 0;
    unsigned long long written_ = 0;
    std::thread writer_;
};

}  // namespace ballplate::pipeline
