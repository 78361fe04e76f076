#pragma once

#include <array>
#include <optional>
#include <vector>

#include "ballplate/config/rig_config.hpp"
#include "ballplate/control/ball_estimator.hpp"
#include "ballplate/control/pid_gains.hpp"
#include "ballplate/control/setpoint.hpp"
#include "ballplate/kinematics/plate_pose.hpp"
#include "ballplate/twin/ball_physics.hpp"
#include "ballplate/twin/scenario.hpp"

namespace ballplate::twin {

/// The state of the closed loop at one recording instant.
struct SimSample {
    double timeS = 0.0;
    BallState ball;                    ///< the true ball
    control::Setpoint setpoint;        ///< the setpoint in force
    kinematics::Tilt commandTilt;      ///< the controller's latest command
    kinematics::Tilt plateTilt;        ///< the tilt the plate really has (FK of the horns)
    kinematics::PlatePose plate;       ///< its full pose (for rendering what the camera sees)
    std::array<double, 3> pulsesUs{};  ///< PCA9685 registers
};

/// A whole closed-loop run.
struct SimRun {
    std::vector<SimSample> samples;  ///< every 10 ms
    std::optional<double> fellAtS;
    int controlSteps = 0;
    int ikFailures = 0;  ///< clamped commands the IK still refused (should stay 0)
    std::vector<control::TargetRecord> sequence;  ///< how each target of a sequence went
    bool sequenceFinished = false;                ///< every target was done or gave up
};

/// One exposure of a camera watching a run: the sample in force and whether the ball was still
/// on the plate.
struct CameraFrame {
    const SimSample* sample = nullptr;
    bool ballOnPlate = true;
};

/// The frames a camera at `fps` takes of `run`: frame k at k / fps, from 0 to the run's end.
std::vector<CameraFrame> cameraFrames(const SimRun& run, double fps);

/// `estimator` as the rig file describes the plate: the rig's ball and, when the file holds it,
/// how fast that ball loses speed by itself. The loop on the twin and the live loop both use it.
control::EstimatorParams estimatorOnRig(const config::RigConfig& rig,
                                        control::EstimatorParams estimator);

/// Runs `scenario` on the twin with the camera model, the controller and the real IK and servo
/// map in the loop; throws config::ConfigError if the scenario does not fit the rig.
SimRun runClosedLoop(const config::RigConfig& rig, const Scenario& scenario,
                     const control::ControllerGains& gains,
                     const control::EstimatorParams& estimator = {});

}  // namespace ballplate::twin
