#pragma once

namespace ballplate {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kGravityMps2 = 9.80665;

/// Degrees to radians.
constexpr double degToRad(double deg) {
    return deg * kPi / 180.0;
}
/// Radians to degrees.
constexpr double radToDeg(double rad) {
    return rad * 180.0 / kPi;
}
/// Centimetres to metres.
constexpr double cmToM(double cm) {
    return cm / 100.0;
}
/// Metres to centimetres.
constexpr double mToCm(double m) {
    return m * 100.0;
}

}  // namespace ballplate
