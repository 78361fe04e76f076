#include "ballplate/safety/rig_watch.hpp"

#include "ballplate/rig/alarm.hpp"

namespace ballplate::safety {

void RigWatch::start(const rig::Rig& rig) {
    const rig::RigHealth health = rig.health();
    lastResets_ = health.resets;
    lastReconnects_ = health.reconnects;
    wasConnected_ = health.connected;
    alarmClearDeadlineS_ = -1.0;
}

void RigWatch::clearing(const rig::Rig& rig, double nowS) {
    if (rig.health().alarm != 0)
        alarmClearDeadlineS_ = nowS + 1.0;
}

bool RigWatch::check(const rig::Rig& rig, Seat& seat, double nowS) {
    const rig::RigHealth health = rig.health();
    bool atNeutral = false;
    // A lost link leaves the firmware to its watchdog, which levels the plate; one that comes
    // back is a board in an unknown state (a power dip re-enumerates the USB port, and its boot
    // banner then opens the new link rather than counting as a reset).
    if (wasConnected_ && !health.connected)
        seat.fault("the link to the firmware was lost (" + health.lastError +
                   "); its watchdog levels the plate");
    wasConnected_ = health.connected;
    if (health.reconnects > lastReconnects_) {
        lastReconnects_ = health.reconnects;
        atNeutral = true;
        seat.fault("the link to the firmware came back after a loss; the plate is at neutral");
    }
    if (health.resets > lastResets_) {
        lastResets_ = health.resets;
        atNeutral = true;  // the firmware booted to neutral: the operator decides what next
        seat.fault("the firmware restarted (a reset or a power dip); the plate went to neutral");
    }
    if (health.alarm == 0)
        alarmClearDeadlineS_ = -1.0;
    else if (nowS > alarmClearDeadlineS_)
        seat.fault("firmware alarm " + std::to_string(health.alarm) + ": " +
                       rig::alarmMeaning(health.alarm),
                   true);
    return atNeutral;
}

}  // namespace ballplate::safety
