#pragma once

#include "ballplate/twin/twin_params.hpp"

// The twins with worse parts that the motion targets name, shared by the tests and the bench
// that hold the controller to them.
namespace ballplate::testing {

/// The default twin, or one with one part worse than the default.
struct WorsePart {
    const char* name;
    void (*apply)(twin::TwinParams&);
};

/// The twin as it ships.
inline constexpr WorsePart kDefaultParts{"default twin", [](twin::TwinParams&) {}};
/// A camera that delivers each frame 100 ms after its exposure (the default's 50 ms doubled).
inline constexpr WorsePart kSlowCamera{"100 ms camera latency",
                                       [](twin::TwinParams& t) { t.cameraLatencyS = 0.100; }};
/// 1° of gear play at each horn (the default's 0.5° doubled).
inline constexpr WorsePart kGearPlay{"1 deg backlash",
                                     [](twin::TwinParams& t) { t.servoBacklashDeg = 1.0; }};
/// Horns fitted 1.5° off level, alternately up and down, which the rig file does not know.
inline constexpr WorsePart kHornsOff{"horns off by +1.5/-1.5/+1.5 deg", [](twin::TwinParams& t) {
                                         t.servoTrimErrorDeg = {1.5, -1.5, 1.5};
                                     }};

}  // namespace ballplate::testing
