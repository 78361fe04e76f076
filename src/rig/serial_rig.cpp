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
        actual += (i ? "," : "") + std::to_string(channel);
    }
    if (!same) {
        throw link::LinkError(firmware.port() +
                              ": firmware drives servos 1-3 on PCA9685 channels " + actual +
                              " but the rig file says " + std::to_string(expected[0]) + "," +
                              std::to_string(expected[1]) + "," + std::to_string(expected[2]) +
                              "; set them with `ballplate link --port " + firmware.port() +
                              " settings ch1=... ch2=... ch3=...`");
    }
}

}  // namespace

SerialRig::SerialRig(std::string port, SerialRigOptions options)
    : port_(std::move(port)), options_(options) {}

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
}

RigHealth SerialRig::health() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return health_;
}

void SerialRig::run() {
    using Clock = std::chrono::steady_clock;
    const auto period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(1.0 / options_.rateHz));
    auto backoff = options_.firstBackoff;
    bool everConnected = false;
    while (!stop_) {
        std::unique_ptr<link::FirmwareLink> firmware;
        try {
            firmware = std::make_unique<link::FirmwareLink>(port_, options_.bootWait);
            if (options_.expectedChannels)
                verifyChannels(*firmware, *options_.expectedChannels);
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
        {
            std::lock_guard<std::mutex> lock(mutex_);
            if (everConnected)
                ++health_.reconnects;
            everConnected = true;
            health_.connected = true;
            health_.lastError.clear();
            health_.firmwareVersion = firmware->banner().firmwareVersion;
            connectedOnce_ = true;
        }
        changed_.notify_all();
        // The link's counters start at zero with each connection; the rig's run on.
        RigHealth base;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            base = health_;
        }
        try {
            auto next = Clock::now();
            while (!stop_) {
                std::optional<std::array<double, 3>> setpoint;
                {
                    std::lock_guard<std::mutex> lock(mutex_);
                    setpoint = latest_;
                }
                if (clearRequested_.exchange(false)) {
                    firmware->request("CLEAR", options_.replyTimeout);
                    std::lock_guard<std::mutex> lock(mutex_);
                    health_.alarm = firmware->lastAlarm();
                }
                if (setpoint)
                    firmware->sendSetpoint(*setpoint);
                next += period;
                firmware->collectReplies(
                    std::chrono::duration_cast<std::chrono::milliseconds>(
                        std::max(next - Clock::now(), Clock::duration::zero())),
                    options_.replyTimeout);
                if (!setpoint)
                    firmware->pollPushes(std::chrono::milliseconds(0));
                const link::LinkHealth& h = firmware->health();
                std::lock_guard<std::mutex> lock(mutex_);
                health_.roundTripS = h.lastRoundTripS;
                health_.setpointsSent = base.setpointsSent + h.streamed;
                health_.misses = base.misses + h.misses;
                health_.resets = base.resets + h.resets;
                health_.alarm = firmware->lastAlarm();
            }
            if (levelOnStop_)
                firmware->request("LEVEL");
        } catch (const link::LinkError& e) {
            std::lock_guard<std::mutex> lock(mutex_);
            health_.connected = false;
            health_.lastError = e.what();  // unplugged: reconnect with back-off
        }
    }
}

}  // namespace ballplate::rig
