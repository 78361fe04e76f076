#include "ballplate/safety/supervisor.hpp"

#include "ballplate/common/event_log.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <system_error>
#include <thread>

namespace ballplate::safety {

namespace {

using common::LogLevel;

struct StateSeen {
    Arming arming;
    std::string reason;
};

// Every change of a seat's state goes to the event log: what it was, what it is, and why.
void logTransition(const std::string& holder, const StateSeen& before, const StateSeen& after) {
    if (before.arming == after.arming && before.reason == after.reason)
        return;
    const LogLevel level = after.arming == Arming::Alarm     ? LogLevel::Error
                           : after.arming == Arming::Stopped ? LogLevel::Warning
                                                             : LogLevel::Info;
    std::string text =
        holder + ": " + armingName(before.arming) + " -> " + armingName(after.arming);
    if (!after.reason.empty())
        text += " (" + after.reason + ")";
    common::logEvent(level, "safety", text);
}

// One name per device: /dev/serial/by-id/… and /dev/ttyACM0 are the same port.
std::string portKey(const std::string& port) {
    std::error_code error;
    const auto canonical = std::filesystem::weakly_canonical(port, error);
    return error ? port : canonical.string();
}

}  // namespace

Seat::Seat(std::string holder, std::string port, std::string unreachableWhy)
    : holder_(std::move(holder)),
      port_(std::move(port)),
      unreachableWhy_(std::move(unreachableWhy)) {}

std::string Seat::port() const {
    std::lock_guard<std::mutex> lock(mutex_);
    if (rig_ && rig_->kind() == rig::RigKind::Serial)
        return rig_->name();
    return port_;
}

void Seat::hold(std::shared_ptr<rig::Rig> rig) {
    StateSeen before, after;
    std::string name;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        before = {state_.state(), state_.reason()};
        rig_ = std::move(rig);
        if (rig_ && rig_->kind() == rig::RigKind::Serial)
            state_.disarm(rig_->name() +
                          " connected: the plate is held level until you choose Level");
        after = {state_.state(), state_.reason()};
        name = rig_ ? rig_->name() : std::string();
    }
    if (!name.empty())
        common::logEvent(LogLevel::Info, "safety", holder_ + " holds " + name);
    logTransition(holder_, before, after);
}

void Seat::release() {
    std::string name;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        name = rig_ ? rig_->name() : std::string();
        rig_.reset();
    }
    if (!name.empty())
        common::logEvent(LogLevel::Info, "safety", holder_ + " let go of " + name);
}

std::shared_ptr<rig::Rig> Seat::rig() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return rig_;
}

bool Seat::holdsRealRig() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return rig_ && rig_->kind() == rig::RigKind::Serial;
}

Arming Seat::arming() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return state_.state();
}

std::string Seat::reason() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return state_.reason();
}

std::string Seat::fault() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return isLatched(state_.state()) ? state_.reason() : std::string();
}

template <typename Change>
auto Seat::changeState(Change&& change) {
    StateSeen before, after;
    auto result = [&] {
        std::lock_guard<std::mutex> lock(mutex_);
        before = {state_.state(), state_.reason()};
        auto r = change();
        after = {state_.state(), state_.reason()};
        return r;
    }();
    logTransition(holder_, before, after);
    return result;
}

void Seat::disarm(const std::string& why) {
    changeState([&] {
        state_.disarm(why);
        return true;
    });
}

void Seat::fault(const std::string& why, bool alarm) {
    changeState([&] {
        state_.latch(alarm ? Arming::Alarm : Arming::Stopped, why);
        return true;
    });
}

void Seat::clear() {
    const std::shared_ptr<rig::Rig> rig = changeState([&] {
        state_.clear();
        return rig_;
    });
    common::logEvent(LogLevel::Info, "safety", holder_ + ": the operator cleared the stop");
    if (rig)
        rig->clearAlarm();
}

bool Seat::armForRun() {
    return changeState([&] { return state_.armForRun(); });
}

void Seat::choose() {
    changeState([&] {
        state_.choose();
        return 0;
    });
}

Arming Seat::follow(bool wantsMotion, bool mayMove, const std::string& whyNot) {
    return changeState([&] { return state_.follow(wantsMotion, mayMove, whyNot); });
}

StopOutcome Seat::stop(const std::string& why) {
    StopOutcome outcome = stopRig(why);
    const LogLevel level = outcome.rigStopped ? LogLevel::Warning : LogLevel::Error;
    common::logEvent(level, "safety",
                     "STOP for " + holder_ +
                         (outcome.rigName.empty() ? "" : " on " + outcome.rigName) + " (" + why +
                         "): " + outcome.detail);
    return outcome;
}

StopOutcome Seat::stopRig(const std::string& why) {
    const std::shared_ptr<rig::Rig> rig = changeState([&] {
        state_.latch(Arming::Stopped, why);
        return rig_;
    });
    StopOutcome outcome;
    outcome.holder = holder_;
    if (!rig && !unreachableWhy_.empty()) {
        outcome.rigName = port_;
        outcome.rigStopped = false;
        outcome.detail = unreachableWhy_;
        return outcome;
    }
    if (!rig || rig->kind() != rig::RigKind::Serial) {
        outcome.detail = "levelled by the loop";
        if (rig)
            outcome.rigName = rig->name();
        return outcome;
    }
    outcome.rigName = rig->name();
    outcome.rigStopped = false;
    // A write can fail on a port that is reconnecting; a short retry often gets through.
    constexpr int kAttempts = 3;
    for (int attempt = 1; attempt <= kAttempts && !outcome.rigStopped; ++attempt) {
        outcome.attempts = attempt;
        outcome.rigStopped = rig->emergencyStop();
        if (!outcome.rigStopped && attempt < kAttempts)
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    outcome.detail = outcome.rigStopped
                         ? "the stop byte went out: the firmware eases the plate to level"
                         : "the stop byte could not be sent (no link): no setpoint is sent, so "
                           "the firmware's watchdog levels the plate";
    if (!outcome.rigStopped) {
        changeState([&] {
            state_.latch(Arming::Stopped, rig->name() + ": " + outcome.detail);
            return true;
        });
    }
    return outcome;
}

Supervisor& Supervisor::global() {
    static Supervisor supervisor;
    return supervisor;
}

std::shared_ptr<Seat> Supervisor::open(const std::string& holder) {
    auto seat = std::make_shared<Seat>(holder);
    std::lock_guard<std::mutex> lock(mutex_);
    pruneLocked();
    seats_.push_back(seat);
    return seat;
}

std::shared_ptr<Seat> Supervisor::openOnPort(const std::string& holder, const std::string& port,
                                             const std::string& unreachableWhy) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (const std::string owner = holderOfLocked(port); !owner.empty()) {
        const std::string why = port + " is held by the " + owner +
                                ": switch the window to the digital twin and disconnect it "
                                "(Source → Disconnect), or wait for it to finish, first";
        common::logEvent(LogLevel::Warning, "safety", holder + " refused: " + why);
        throw PortHeld(why);
    }
    auto seat = std::make_shared<Seat>(holder, port, unreachableWhy);
    pruneLocked();
    seats_.push_back(seat);
    return seat;
}

void Supervisor::pruneLocked() {
    seats_.erase(std::remove_if(seats_.begin(), seats_.end(),
                                [](const std::weak_ptr<Seat>& s) { return s.expired(); }),
                 seats_.end());
}

std::string Supervisor::holderOf(const std::string& port) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return holderOfLocked(port);
}

std::string Supervisor::holderOfLocked(const std::string& port) const {
    const std::string wanted = portKey(port);
    for (const auto& weak : seats_) {
        const auto seat = weak.lock();
        const std::string held = seat ? seat->port() : std::string();
        if (!held.empty() && portKey(held) == wanted)
            return seat->holder();
    }
    return {};
}

std::vector<std::shared_ptr<Seat>> Supervisor::seats() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::shared_ptr<Seat>> alive;
    for (const auto& weak : seats_) {
        if (auto seat = weak.lock())
            alive.push_back(std::move(seat));
    }
    return alive;
}

std::vector<StopOutcome> Supervisor::stopAll(const std::string& why) {
    std::vector<StopOutcome> outcomes;
    for (const auto& seat : seats())  // a copy: a stop never waits on another open()
        outcomes.push_back(seat->stop(why));
    return outcomes;
}

std::string describeStopFailures(const std::vector<StopOutcome>& outcomes) {
    std::string text;
    for (const auto& o : outcomes) {
        if (o.rigStopped)
            continue;
        if (!text.empty())
            text += "; ";
        text += o.rigName + " (" + o.holder + "): " + o.detail;
    }
    return text;
}

}  // namespace ballplate::safety
