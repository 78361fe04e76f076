#include "ballplate/rig/serial_rig.hpp"

#include <algorithm>

#include "ballplate/link/firmware_link.hpp"

namespace ballplate::rig {
namespace {

// Throws LinkError if the firmware's channel settings are not `expected`.
void verifyChannels(link::FirmwareLink& firmware, const std::array<int, 3>& expected) {
    std::string actual;
    bool same = true;
    for (int i = 0; i < 3; ++i) {
        const link::Reply reply = firmware.request("GET ch" + std::to_string(i + 1));
        if (!reply.ok)
            throw link::LinkError(firmware.port() + ": cannot read the channel settings");
        const int channel = std::stoi(reply.payload.substr(reply.payload.find('=') + 1));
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

}  // namespace

SerialRigOptions SerialRigOptions::forRig(const config::RigConfig& rig) {
    SerialRigOptions options;
    options.expectedChannels = rig.channels();
    options.expectedSettings = firmwareSettingsFor(rig);
    return options;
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
    std::lock_guard<std::mutex> lock(mutex_);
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
    auto backoff = options_.firstBackoff;
    bool everConnected = false;
    while (!stop_) {
        std::unique_ptr<link::FirmwareLink> firmware;
        std::vector<std::string> mismatch;
        try {
            firmware = std::make_unique<link::FirmwareLink>(port_, options_.bootWait);
            if (options_.expectedChannels)
                verifyChannels(*firmware, *options_.expectedChannels);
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
        next += period;
        firmware.collectReplies(std::chrono::duration_cast<std::chrono::milliseconds>(
                                    std::max(next - Clock::now(), Clock::duration::zero())),
                                options_.replyTimeout);
        if (!setpoint)
            firmware.pollPushes(std::chrono::milliseconds(0));
        const link::LinkHealth& h = firmware.health();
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
