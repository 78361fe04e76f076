#include "ballplate/pipeline/telemetry_recorder.hpp"

#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "ballplate/config/json_fields.hpp"

namespace ballplate::pipeline {
namespace {

constexpr std::size_t kMaxQueued = 512;  // about 17 s of frames at 30 fps

// The mode as a number: CSV loaders such as PlotJuggler's plot numeric columns, and a text
// column would come in as a string series at best. 0 level, 1 manual, 2 balance, 3 stopped.
int modeCode(const LoopSnapshot& s) {
    if (s.stopped)
        return 3;
    switch (s.mode) {
        case LoopMode::Balance:
            return 2;
        case LoopMode::Manual:
            return 1;
        case LoopMode::Level:
            break;
    }
    return 0;
}

std::string rowOf(const LoopSnapshot& s) {
    char row[512];
    const auto& t = s.timings;
    std::snprintf(
        row, sizeof row,
        "%.6f,%d,%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.2f,%.2f,%.2f,%.6f,%.6f,%.6f,%.6f,%.6f,"
        "%.6f,%.6f\n",
        s.timeS, modeCode(s), s.ballFound ? 1 : 0, s.ballXM, s.ballYM, s.setpoint.xM, s.setpoint.yM,
        s.commandTilt.alphaRad, s.commandTilt.betaRad, s.pulsesUs[0], s.pulsesUs[1], s.pulsesUs[2],
        t.captureS, t.plateS, t.ballS, t.controlS, t.sendS, t.totalS, t.endToEndS);
    return row;
}

}  // namespace

std::string TelemetryRecorder::header() {
    return "time_s,mode_code,ball_found,ball_x_m,ball_y_m,setpoint_x_m,setpoint_y_m,tilt_alpha_rad,"
           "tilt_beta_rad,pulse1_us,pulse2_us,pulse3_us,capture_s,plate_s,ball_s,control_s,send_s,"
           "total_s,end_to_end_s";
}

TelemetryRecorder::TelemetryRecorder(const std::string& csvPath, const std::string& videoPath,
                                     double fps, const cv::Size& frameSize)
    : csv_(csvPath), frameSize_(frameSize), videoPath_(videoPath), fps_(fps > 0 ? fps : 30.0) {
    if (!csv_)
        throw config::ConfigError(csvPath + ": cannot create the telemetry file");
    // Recording could be asked for before the first frame (a loaded machine): then the size
    // comes with that frame.
    if (!videoPath_.empty() && frameSize_.area() > 0 &&
        !video_.open(videoPath_, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps_, frameSize_))
        throw config::ConfigError(videoPath_ + ": cannot create the video file");
    csv_ << header() << "\n";
    writer_ = std::thread([this] {
        // The thread's root: an OpenCV or stream error ends the recording, told, not the process.
        try {
            writeLoop();
        } catch (const std::exception& e) {
            stopAfterFailure(e.what());
        } catch (...) {
            stopAfterFailure("unknown error");
        }
    });
}

TelemetryRecorder::~TelemetryRecorder() {
    finish();
}

void TelemetryRecorder::finish() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
    }
    wake_.notify_one();
    std::lock_guard<std::mutex> joining(finishMutex_);
    if (writer_.joinable())
        writer_.join();
}

void TelemetryRecorder::record(const LoopSnapshot& snapshot) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        if (stop_)
            return;
        if (queue_.size() >= kMaxQueued) {
            ++dropped_;
            return;
        }
        queue_.push_back({rowOf(snapshot), videoPath_.empty() ? cv::Mat() : snapshot.frame});
    }
    wake_.notify_one();
}

unsigned long long TelemetryRecorder::dropped() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
}

std::string TelemetryRecorder::videoProblem() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return videoProblem_;
}

unsigned long long TelemetryRecorder::written() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return written_;
}

void TelemetryRecorder::stopAfterFailure(const std::string& why) {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    queue_.clear();
    videoProblem_ = "recording stopped: " + why;
}

void TelemetryRecorder::writeLoop() {
    while (true) {
        Entry entry;
        {
            std::unique_lock<std::mutex> lock(mutex_);
            wake_.wait(lock, [this] { return stop_ || !queue_.empty(); });
            if (queue_.empty())
                break;  // stopping, and everything is written
            entry = std::move(queue_.front());
            queue_.pop_front();
        }
        csv_ << entry.row;
        if (!entry.frame.empty() && !video_.isOpened() && videoProblem().empty()) {
            frameSize_ = entry.frame.size();
            if (!video_.open(videoPath_, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps_,
                             frameSize_)) {
                std::lock_guard<std::mutex> lock(mutex_);
                videoProblem_ = videoPath_ + ": cannot create the video file";
            }
        }
        if (!entry.frame.empty() && video_.isOpened()) {
            if (entry.frame.size() != frameSize_)  // the source changed while recording
                cv::resize(entry.frame, entry.frame, frameSize_);
            video_.write(entry.frame);
        }
        std::lock_guard<std::mutex> lock(mutex_);
        ++written_;
    }
    csv_.close();
    video_.release();
}

}  // namespace ballplate::pipeline
