#include <iostream>
#include <nlohmann/json.hpp>

#include "ballplate/common/units.hpp"
#include "ballplate/kinematics/forward_kinematics.hpp"
#include "ballplate/kinematics/inverse_kinematics.hpp"
#include "commands.hpp"

namespace ballplate::app {
namespace {

constexpr const char* kIkHelp =
    R"(usage: ballplate ik --alpha DEG --beta DEG [--height CM] [--method exact|thesis] [--rig FILE]

Servo angles for a plate tilt (alpha about x, beta about y, thesis convention), as JSON:
  servo_deg         servo 1 to 3 (0 = horn horizontal, positive raises the elbow)
  normal_error_deg  how far the plate normal that these angles really give misses the command
  pulse_us          the pulses the rig configuration maps them to (null if out of range)
  reachable         whether the rig can take this tilt (tilt limit and servo pulse range)
  plate             the parasitic centre shift and spin of the pose, in cm and degrees
)";

constexpr const char* kFkHelp = R"(usage: ballplate fk --servo DEG DEG DEG [--rig FILE]

The plate pose three servo angles produce, as JSON: alpha_deg, beta_deg, height_cm, x_cm,
y_cm, yaw_deg.
)";

nlohmann::json poseJson(const kinematics::PlatePose& pose) {
    return {{"alpha_deg", radToDeg(pose.alphaRad)},
            {"beta_deg", radToDeg(pose.betaRad)},
            {"height_cm", mToCm(pose.heightM)},
            {"x_cm", mToCm(pose.xM)},
            {"y_cm", mToCm(pose.yM)},
            {"yaw_deg", radToDeg(pose.yawRad)}};
}

}  // namespace

int runIkCommand(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::cout << kIkHelp;
        return 0;
    }
    CliArgs args;
    args.option("--alpha", 1).option("--beta", 1).option("--height", 1).option("--method", 1);
    declareRigOption(args);
    args.parse(argc, argv, 2);
    const config::RigConfig rig = loadRigFromArgs(args);
    const kinematics::Tilt tilt{degToRad(args.numberIn("--alpha", -90.0, 90.0)),
                                degToRad(args.numberIn("--beta", -90.0, 90.0))};
    // Above the base and within a metre; whether the linkage reaches it is the IK's answer.
    const double heightM = cmToM(args.has("--height") ? args.numberIn("--height", 0.1, 100.0)
                                                      : mToCm(rig.geometry.neutralHeightM));
    const std::string method = args.text("--method", "exact");
    if (method != "exact" && method != "thesis") {
        throw UsageError("--method must be exact or thesis");
    }
    const auto ik = method == "exact" ? kinematics::solveExactIk(rig.geometry, tilt, heightM)
                                      : kinematics::solveThesisIk(rig.geometry, tilt, heightM);
    if (!ik) {
        std::cerr << "ballplate ik: unreachable: " << ik.error() << "\n";
        return 2;
    }
    const auto fk = kinematics::solveFk(rig.geometry, ik.value().servoRad, &ik.value().pose);
    const kinematics::ReachableTilt reach(rig.geometry, rig.servoMap(), rig.tiltLimitRad, heightM);
    const auto limits = reach.solve(tilt);
    const auto pulses = rig.servoMap().pulsesUsFor(ik.value().servoRad);

    nlohmann::json out;
    out["method"] = method;
    out["alpha_deg"] = radToDeg(tilt.alphaRad);
    out["beta_deg"] = radToDeg(tilt.betaRad);
    out["height_cm"] = mToCm(heightM);
    out["servo_deg"] = nlohmann::json::array();
    for (double angle : ik.value().servoRad)
        out["servo_deg"].push_back(radToDeg(angle));
    out["normal_error_deg"] = fk ? nlohmann::json(radToDeg(kinematics::angleBetweenRad(
                                       fk.value().normal(), kinematics::tiltNormal(tilt))))
                                 : nlohmann::json();
    out["pulse_us"] = pulses ? nlohmann::json(pulses.value()) : nlohmann::json();
    out["reachable"] = limits.ok();
    if (!limits)
        out["limit"] = limits.error();
    if (fk)
        out["plate"] = poseJson(fk.value());
    std::cout << out.dump(2) << "\n";
    return 0;
}

int runFkCommand(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::cout << kFkHelp;
        return 0;
    }
    CliArgs args;
    args.option("--servo", 3);
    declareRigOption(args);
    args.parse(argc, argv, 2);
    const config::RigConfig rig = loadRigFromArgs(args);
    kinematics::ServoAngles angles{};
    for (int i = 0; i < 3; ++i)
        angles[i] = degToRad(args.numberIn("--servo", -180.0, 180.0, i));
    const auto fk = kinematics::solveFk(rig.geometry, angles);
    if (!fk) {
        std::cerr << "ballplate fk: " << fk.error() << "\n";
        return 2;
    }
    std::cout << poseJson(fk.value()).dump(2) << "\n";
    return 0;
}

}  // namespace ballplate::app
