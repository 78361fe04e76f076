#pragma once

#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "ballplate/rig/rig.hpp"
#include "ballplate/safety/arming.hpp"

namespace ballplate::safety {

/// What a stop did on one seat.
struct StopOutcome {
    std::string holder;      ///< the seat's holder ("control loop", "commissioning")
    std::string rigName;     ///< its rig, empty if none
    bool rigStopped = true;  ///< the rig's own stop went out (true when there is no real rig)
    int attempts = 0;        ///< how often the rig's stop was tried
    std::string detail;      ///< for people: what the plate is doing now
};

/// One holder of a rig (the window's loop, a commissioning run, the flasher): its rig, if
/// any, and that rig's arming state. Every method is safe from any thread. Made by
/// Supervisor::open, and gone from the supervisor's registry with its last owner.
class Seat {
  public:
    /// A seat for `holder`; `port` is the serial port it claims before it holds a rig (the
    /// flasher's avrdude, a commissioning run opening its rig), empty for none. A stop on a
    /// seat that claims a port but holds no rig cannot reach the plate: `unreachableWhy` says
    /// what the plate does then (empty: nothing of ours drives it, the stop counts as done).
    explicit Seat(std::string holder, std::string port = {}, std::string unreachableWhy = {});

    /// Who holds this seat, for people.
    const std::string& holder() const { return holder_; }
    /// The serial port this seat holds or claims, empty if none.
    std::string port() const;

    /// Takes `rig` as this seat's: a real rig is Disarmed until the operator chooses Level.
    void hold(std::shared_ptr<rig::Rig> rig);
    /// Lets go of the rig (the caller levels and closes it); the state stays as it is, so a
    /// seat left disarmed is armed again only by the operator's Level.
    void release();
    /// The rig held, or null.
    std::shared_ptr<rig::Rig> rig() const;
    /// True if the rig held can move a real plate.
    bool holdsRealRig() const;

    /// The state now, and why.
    Arming arming() const;
    std::string reason() const;
    /// The latched reason (Stopped or Alarm), empty if nothing is latched.
    std::string fault() const;

    /// Held level until Level is chosen again (the source changed under a real rig).
    void disarm(const std::string& why);
    /// A fault the loop depends on: latched Stopped (`alarm`: the firmware's alarm latch).
    void fault(const std::string& why, bool alarm = false);
    /// The operator's acknowledgement: Disarmed, and the firmware's alarm cleared. Never
    /// leaves the seat stuck: choosing Level then arms as after a connect.
    void clear();
    /// The operator started a run that moves the rig by itself (see ArmingState::armForRun).
    bool armForRun();
    /// The operator chose a mode just now (see ArmingState::choose).
    void choose();
    /// One tick of the operator's wish (see ArmingState::follow).
    Arming follow(bool wantsMotion, bool mayMove, const std::string& whyNot = {});

    /// The stop, from any thread: latched Stopped for `why` now, and the rig's own stop (the
    /// firmware's stop byte) tried up to three times. Says what it did.
    StopOutcome stop(const std::string& why);

  private:
    // Runs `change` on the state under the lock, then logs what changed; returns its result.
    template <typename Change>
    auto changeState(Change&& change);
    StopOutcome stopRig(const std::string& why);

    std::string holder_;
    std::string port_;
    std::string unreachableWhy_;
    mutable std::mutex mutex_;
    ArmingState state_;
    std::shared_ptr<rig::Rig> rig_;
};

/// The one place that knows every seat that can move a plate, and the one stop that reaches
/// them all: STOP, Esc, a fault in the window, `link stop` on the command line. Panels and
/// dialogs ask it to change a seat's state and show what it reports.
class Supervisor {
  public:
    /// The process's supervisor, which the window, commissioning and the CLI share.
    static Supervisor& global();

    /// A new seat for `holder`, registered until its last shared_ptr goes.
    std::shared_ptr<Seat> open(const std::string& holder);
    /// A new seat for `holder` that claims serial `port` (see Seat::Seat). Throws PortHeld,
    /// naming the holder and how to free it, while another seat holds or claims that port.
    std::shared_ptr<Seat> openOnPort(const std::string& holder, const std::string& port,
                                     const std::string& unreachableWhy = {});
    /// The holder of the seat that holds or claims `port` now, empty if none.
    std::string holderOf(const std::string& port) const;
    /// Stops every registered seat now for `why`; what each did.
    std::vector<StopOutcome> stopAll(const std::string& why);
    /// The seats registered now (alive), for the window and the tests.
    std::vector<std::shared_ptr<Seat>> seats() const;

  private:
    void pruneLocked();
    std::string holderOfLocked(const std::string& port) const;

    mutable std::mutex mutex_;
    std::vector<std::weak_ptr<Seat>> seats_;
};

/// A port is held by another seat; the message names it and how to free it.
class PortHeld : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// One line for people about a set of stop outcomes ("" when every rig stopped).
std::string describeStopFailures(const std::vector<StopOutcome>& outcomes);

}  // namespace ballplate::safety
