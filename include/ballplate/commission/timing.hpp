#pragma once

#include "ballplate/commission/plate_probe.hpp"
#include "ballplate/common/result.hpp"
#include "ballplate/config/rig_config.hpp"

namespace ballplate::commission {

/// What lies between a command and the camera seeing its effect.
struct RigTiming {
    double endToEndS = 0.0;            ///< command → the frame showing the motion is available
    double actuatorDeadTimeS = 0.0;    ///< command → the plate starts to move (exposure time)
    double cameraLatencyS = 0.0;       ///< exposure → the frame is available
    bool fromFrameTimestamps = false;  ///< latency from the frames' own stamps (else derived)
    double slewDegPerS = 0.0;          ///< the servos' horn speed on a large step
    double frameIntervalS = 0.0;       ///< mean time between frames
    double frameJitterS = 0.0;         ///< its standard deviation
    int steps = 0;                     ///< steps measured
    int rampFrames = 0;                ///< frames caught mid-ramp, which the fits rest on
};

/// Steps each servo in turn by 2·`stepDeg` of horn, `repeats` times each way, watching its
/// horn angle frame by frame. The ramp's line gives the slew and, where it leaves the start,
/// the dead time. Frames whose exposure stamps lie before their arrival (a camera backend that
/// stamps them) give the camera latency directly; otherwise it is the end-to-end delay less the
/// link (half the rig's reported round trip) and the wait for the next PWM frame (half a period).
/// Needs a trimmed rig; fails when too few frames catch a ramp.
Result<RigTiming> measureTiming(PlateProbe& probe, const config::RigConfig& rig, double roundTripS,
                                double stepDeg = 16.0, int repeats = 4);

}  // namespace ballplate::commission
