#include "ballplate/safety/arming.hpp"

namespace ballplate::safety {

std::string armingName(Arming arming) {
    switch (arming) {
        case Arming::Disarmed:
            return "disarmed";
        case Arming::Level:
            return "level";
        case Arming::Armed:
            return "armed";
        case Arming::Stopped:
            return "stopped";
        case Arming::Alarm:
            return "alarm";
    }
    return "unknown";
}

void ArmingState::disarm(const std::string& why) {
    if (isLatched(state_))
        return;  // a latched stop keeps its reason; the clear disarms anyway
    state_ = Arming::Disarmed;
    reason_ = why;
}

void ArmingState::latch(Arming stoppedOrAlarm, const std::string& why) {
    if (!isLatched(state_)) {
        state_ = stoppedOrAlarm;
        reason_ = why;
        return;
    }
    if (stoppedOrAlarm == Arming::Alarm)
        state_ = Arming::Alarm;  // the firmware's own latch outranks ours: both need a clear
    // Bounded: a fault repeated every tick must not grow the text without end.
    if (reason_.find(why) == std::string::npos && reason_.size() < 1000)
        reason_ += "; then " + why;
}

void ArmingState::clear() {
    if (!isLatched(state_))
        return;
    state_ = Arming::Disarmed;
    reason_ = "cleared: choose Level, then Manual or Balance";
}

bool ArmingState::armForRun() {
    if (isLatched(state_))
        return false;
    state_ = Arming::Armed;
    reason_.clear();
    return true;
}

void ArmingState::choose() {
    if (state_ != Arming::Disarmed)
        return;
    state_ = Arming::Level;
    reason_.clear();
}

Arming ArmingState::follow(bool wantsMotion, bool mayMove, const std::string& whyNot) {
    if (isLatched(state_))
        return state_;
    if (!wantsMotion) {
        state_ = Arming::Level;
        reason_.clear();
    } else if (!mayMove) {
        if (state_ == Arming::Armed || state_ == Arming::Level) {
            state_ = Arming::Disarmed;
            reason_ = whyNot;
        }
    } else if (state_ == Arming::Level) {
        state_ = Arming::Armed;
        reason_.clear();
    }
    return state_;
}

}  // namespace ballplate::safety
