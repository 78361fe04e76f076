#pragma once

#include <string>

namespace ballplate::safety {

/// Where a seat's rig stands: may it move, and if not, why not.
enum class Arming {
    Disarmed,  ///< just connected, or its source changed: held level until the operator chooses
    Level,     ///< held level by the operator's choice; choosing a mode arms it
    Armed,     ///< moving in the operator's mode (Manual or Balance)
    Stopped,   ///< stopped for a reason (E-stop, fault): level until the operator clears it
    Alarm,     ///< the firmware reported an alarm: level until the operator clears it
};

/// The state's name for people ("disarmed", "armed", …).
std::string armingName(Arming arming);

/// True for the latched states that only the operator's clear ends.
inline bool isLatched(Arming arming) {
    return arming == Arming::Stopped || arming == Arming::Alarm;
}

/// The arming rules of one seat, as a plain state machine: a latched stop lasts until cleared,
/// a clear or a connect disarms, and only an explicit Level followed by a mode arms. Not
/// thread-safe (the Seat guards it).
class ArmingState {
  public:
    /// A seat that holds no real rig starts at Level (the twin may balance at once); one that
    /// does starts Disarmed.
    explicit ArmingState(Arming initial = Arming::Level) : state_(initial) {}

    Arming state() const { return state_; }
    /// Why the state is what it is (empty when armed or levelled by choice).
    const std::string& reason() const { return reason_; }

    /// Held level until the operator chooses Level again (a connect, a source change).
    void disarm(const std::string& why);
    /// Latches Stopped (or Alarm) for `why`; the first cause leads, a different later one is
    /// appended ("; then …").
    void latch(Arming stoppedOrAlarm, const std::string& why);
    /// The operator acknowledged a latched stop: Disarmed, so a mode left on does not restart
    /// by itself. Does nothing when nothing is latched.
    void clear();
    /// The operator started a run that moves the rig itself (commissioning): Armed, unless a
    /// stop is latched (then false).
    bool armForRun();
    /// The operator chose a mode just now (the window's mode selector): a seat held level since
    /// a connect or a clear counts it as choosing Level first, so the next follow may arm. A
    /// latched stop stays latched.
    void choose();
    /// One tick of the operator's wish: `wantsMotion` (Manual or Balance chosen, else Level) and
    /// whether motion is allowed at all now (`mayMove`: a real rig only with a live camera).
    /// Returns the state in force for this tick.
    Arming follow(bool wantsMotion, bool mayMove, const std::string& whyNot = {});

  private:
    Arming state_;
    std::string reason_;
};

}  // namespace ballplate::safety
