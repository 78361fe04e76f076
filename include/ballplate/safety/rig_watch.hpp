#pragma once

#include <memory>

#include "ballplate/rig/rig.hpp"
#include "ballplate/safety/supervisor.hpp"

namespace ballplate::safety {

/// Watches an attached rig's health tick by tick and turns what the loop depends on going
/// wrong (the link lost or back, the firmware restarted, a firmware alarm) into a fault on the
/// seat that holds it.
class RigWatch {
  public:
    /// Starts watching `rig` from its health now (what happened before is not news).
    void start(const rig::Rig& rig);
    /// Checks `rig` at loop time `nowS`, faulting `seat` on what changed; returns true when
    /// the firmware booted or the link came back, so the servos now rest at neutral.
    bool check(const rig::Rig& rig, Seat& seat, double nowS);
    /// The operator cleared the fault: a firmware alarm still showing is given a moment to go
    /// (the firmware's CLEAR takes one) before it counts again.
    void clearing(const rig::Rig& rig, double nowS);

  private:
    unsigned long long lastResets_ = 0;
    unsigned long long lastReconnects_ = 0;
    bool wasConnected_ = false;
    double alarmClearDeadlineS_ = -1.0;
};

}  // namespace ballplate::safety
