#pragma once

#include <deque>

#include "ballplate/rig/rig.hpp"
#include "ballplate/twin/digital_twin.hpp"

namespace ballplate::twin {

/// The digital twin behind the Rig seam: pulses reach its PCA9685 after the link latency.
class TwinRig : public rig::Rig {
  public:
    /// Drives `twin`, which the caller owns and advances (through advanceTo).
    explicit TwinRig(DigitalTwin& twin);

    bool activate() override;
    void deactivate() override;
    void write(const std::array<double, 3>& pulsesUs, double nowS) override;
    rig::RigHealth health() const override;
    std::string name() const override { return "digital twin"; }
    rig::RigKind kind() const override { return rig::RigKind::Twin; }

    /// Runs the twin to `timeS`, delivering each write when its latency has passed.
    void advanceTo(double timeS);

  private:
    struct Pending {
        double atS;
        std::array<double, 3> pulsesUs;
    };
    DigitalTwin& twin_;
    std::deque<Pending> pending_;
    unsigned long long sent_ = 0;
    bool active_ = false;
};

}  // namespace ballplate::twin
