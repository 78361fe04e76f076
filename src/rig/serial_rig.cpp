#include "ballplate/rig/serial_rig.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ballplate/link/firmware_link.hpp"

namespace ballplate::rig {
namespace {

// Throws LinkError if the firmware's channel settings are not `expected`.
void verifyChannels(link::FirmwareLink& firmware, const std::array<int, 3>& expected) {
    std::string actual;
    bool same = true;
    for (int i = 0; i < 3; ++i) {
        const long channel = readFirmwareSetting(firmware, "ch" + std::to_string(i + 1));
        same = same && channel == expected[i];
        if (i > 0)
            actual += ',';
        actual += std::to_string(channel);
    }
    if (!same) {
        throw link::LinkError(
            firmware.port() + ": firmware drives servos 1-3 on PCA9685 channels " + actual +
            " but the rig file says " + std::to_string(expected[0]) + "," +
            std::to_string(expected[1]) + "," + std::to_string(expected[2]) +
            "; set them with `ballplate link --port " + firmware.port() + " settings --from-rig`");
    }
}

// Throws LinkError if the firmware's watchdog would let a stalled host hold the plate tilted
// for longer than kLongestSafeWatchdogMs.
void verifyWatchdog(link::FirmwareLink& firmware) {
    const long wdtMs = readFirmwareSetting(firmware, "wdt");
    if (wdtMs > kLongestSafeWatchdogMs) {
        throw link::LinkError(
            firmware.port() + ": the firmware's watchdog is " + std::to_string(wdtMs) +
            " ms, longer than " + std::to_string(kLongestSafeWatchdogMs) +
            " ms: a stalled host would leave the plate tilted that long; set it "
            "with `ballplate link --port " +
            firmware.port() + " settings wdt=" + std::to_string(kLongestSafeWatchdogMs) + "`");
    }
}

}  // namespace

SerialRigOptions SerialRigOptions::forRig(const config::RigConfig& rig) {
    SerialRigOptions options;
    options.expectedChannels = rig.channels();
    options.expectedSettings = firmwareSettingsFor(rig);
    const kinematics::ServoMap servos = rig.servoMap();
    for (int leg = 0; leg < 3; ++leg) {
        options.pulseRangeUs[leg] = {servos.calibration(leg).pulseMinUs,
                                     servos.calibration(leg).pulseMaxUs};
    }
    return options;
}

std::string pulseProblem(const std::array<double, 3>& pulsesUs,
                         const std::array<std::pair<double, double>, 3>& rangeUs) {
    for (int leg = 0; leg < 3; ++leg) {
        const double us = pulsesUs[leg];
        if (!std::isfinite(us) || us < rangeUs[leg].first || us > rangeUs[leg].second) {
            char text[160];
            std::snprintf(text, sizeof text, "servo %d pulse %.6g us refused: outside %.0f-%.0f us",
                          leg + 1, us, rangeUs[leg].first, rangeUs[leg].second);
            return text;
        }
    }
    return {};
}

SerialRig::SerialRig(std::string port, SerialRigOptions options)
    : port_(std::move(port)), options_(std::move(options)) {}

SerialRig::~SerialRig() {
    stop_ = true;
    changed_.notify_all();
    if (thread_.joinable())
        thread_.join();
}

bool SerialRig::activate() {
    if (!thread_.joinable()) {
        stop_ = false;
        thread_ = std::thread([this] { run(); });
    }
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait_for(lock, options_.bootWait + std::chrono::milliseconds(500),
                      [this] { return connectedOnce_; });
    return health_.connected;
}

void SerialRig::deactivate() {
    levelOnStop_ = true;
    stop_ = true;
    changed_.notify_all();
    if (thread_.joinable())
        thread_.join();
    std::lock_guard<std::mutex> lock(mutex_);
    health_.connected = false;
}

void SerialRig::write(const std::array<double, 3>& pulsesUs, double) {
    const std::string problem = pulseProblem(pulsesUs, options_.pulseRangeUs);
    std::lock_guard<std::mutex> lock(mutex_);
    if (!problem.empty()) {
        // Refused where it is written, whoever sent it; the last good setpoint goes stale, so
        // the watchdog levels the plate if nothing good follows.
        ++health_.refusedByHost;
        health_.lastError = problem;
        return;
    }
    latest_ = pulsesUs;  // an unsent older setpoint is simply replaced
    latestAt_ = Clock::now();
}

RigHealth SerialRig::health() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return health_;
}

bool SerialRig::emergencyStop() {
    stopped_ = true;
    std::lock_guard<std::mutex> lock(liveMutex_);
    if (!live_)
        return false;
    try {
        live_->sendStop();
        return true;
    } catch (const link::LinkError&) {
        return false;
    }
}

void SerialRig::clearAlarm() {
    stopped_ = false;
    clearRequested_ = true;
}

void SerialRig::run() {
    // The thread's root: whatever escapes is a fault the loop shows, never the process's end.
    try {
        connectAndServe();
    } catch (const std::exception& e) {
        fail(std::string("the serial rig's thread stopped: ") + e.what());
    } catch (...) {
        fail("the serial rig's thread stopped on an unknown error");
    }
}

void SerialRig::fail(const std::string& why) {
    stopped_ = true;  // nothing more is sent; the firmware's watchdog levels the plate
    {
        std::lock_guard<std::mutex> lock(mutex_);
        health_.connected = false;
        health_.streaming = false;
        health_.lastError = why;
        connectedOnce_ = true;  // activate() waits no longer
    }
    {
        std::lock_guard<std::mutex> lock(liveMutex_);
        live_ = nullptr;
    }
    changed_.notify_all();
}

void SerialRig::connectAndServe() {
    auto backoff = options_.firstBackoff;
    bool everConnected = false;
    while (!stop_) {
        std::unique_ptr<link::FirmwareLink> firmware;
        std::vector<std::string> mismatch;
        try {
            firmware = std::make_unique<link::FirmwareLink>(port_, options_.bootWait);
            if (options_.expectedChannels)
                verifyChannels(*firmware, *options_.expectedChannels);
            verifyWatchdog(*firmware);
            if (options_.expectedSettings)
                mismatch = compareFirmwareSettings(*firmware, *options_.expectedSettings);
        } catch (const link::LinkError& e) {
            {
                std::lock_guard<std::mutex> lock(mutex_);
                health_.connected = false;
                health_.lastError = e.what();
            }
            changed_.notify_all();
            std::unique_lock<std::mutex> lock(mutex_);
            changed_.wait_for(lock, backoff, [this] { return stop_.load(); });
            backoff = std::min(backoff * 2, options_.maxBackoff);
            continue;
        }
        backoff = options_.firstBackoff;
        RigHealth base;  // the link's counters start at zero with each connection; ours run on
        {
            std::lock_guard<std::mutex> lock(mutex_);
            if (everConnected)
                ++health_.reconnects;
            everConnected = true;
            health_.connected = true;
            health_.lastError.clear();
            health_.firmwareVersion = firmware->banner().firmwareVersion;
            health_.settingsMismatch = mismatch;
            connectedOnce_ = true;
            base = health_;
        }
        {
            std::lock_guard<std::mutex> lock(liveMutex_);
            live_ = firmware.get();
        }
        changed_.notify_all();
        try {
            serve(*firmware, base);
        } catch (const link::LinkError& e) {
            std::lock_guard<std::mutex> lock(mutex_);
            health_.connected = false;
            health_.streaming = false;
            health_.lastError = e.what();  // unplugged: reconnect with back-off
        }
        std::lock_guard<std::mutex> lock(liveMutex_);
        live_ = nullptr;
    }
}

void SerialRig::serve(link::FirmwareLink& firmware, const RigHealth& base) {
    const auto period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(1.0 / options_.rateHz));
    auto next = Clock::now();
    while (!stop_) {
        std::optional<std::array<double, 3>> setpoint;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            // Only a fresh setpoint is worth holding the plate at; a stale one means the loop
            // has stopped, and the firmware's watchdog should level the plate.
            if (latest_ && Clock::now() - latestAt_ <= options_.freshness && !stopped_)
                setpoint = latest_;
        }
        if (clearRequested_.exchange(false)) {
            firmware.request("CLEAR", options_.replyTimeout);
            std::lock_guard<std::mutex> lock(mutex_);
            health_.alarm = firmware.lastAlarm();
        }
        if (writeSettingsRequested_.exchange(false) && options_.expectedSettings) {
            std::string error;
            std::vector<std::string> mismatch;
            try {
                writeFirmwareSettings(firmware, *options_.expectedSettings);
                mismatch = compareFirmwareSettings(firmware, *options_.expectedSettings);
            } catch (const link::LinkError& e) {
                error = e.what();
            }
            std::lock_guard<std::mutex> lock(mutex_);
            health_.settingsMismatch = mismatch;
            health_.lastError = error;
        }
        if (setpoint)
            firmware.sendSetpoint(*setpoint);
        const unsigned long long resetsBefore = firmware.health().resets;
        next += period;
        firmware.collectReplies(std::chrono::duration_cast<std::chrono::milliseconds>(
                                    std::max(next - Clock::now(), Clock::duration::zero())),
                                options_.replyTimeout);
        if (!setpoint)
            firmware.pollPushes(std::chrono::milliseconds(0));
        const link::LinkHealth& h = firmware.health();
        // A boot banner: the board restarted at neutral. Nothing it was sent before may go out
        // again until the operator has seen it and cleared (PROTOCOL.md, "After a restart").
        if (h.resets > resetsBefore) {
            stopped_ = true;
            std::lock_guard<std::mutex> lock(mutex_);
            health_.lastError = "the firmware restarted: nothing is sent until the operator clears";
        }
        std::lock_guard<std::mutex> lock(mutex_);
        health_.roundTripS = h.lastRoundTripS;
        health_.setpointsSent = base.setpointsSent + h.streamed;
        health_.misses = base.misses + h.misses;
        health_.resets = base.resets + h.resets;
        health_.refused = base.refused + h.refusedInAlarm;
        health_.alarm = firmware.lastAlarm();
        health_.streaming = setpoint.has_value();
    }
    if (levelOnStop_)
        firmware.request("LEVEL");
}

}  // namespace ballplate::rig
