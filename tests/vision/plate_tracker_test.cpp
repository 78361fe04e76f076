#include <gtest/gtest.h>

#include <limits>
#include <opencv2/calib3d.hpp>

#include "ballplate/vision/plate_tracker.hpp"

namespace ballplate::vision {
namespace {

// A found pose: board tilted by `tiltDeg` about the camera's x axis, half a metre away.
PlateObservation pose(double tiltDeg, double reprojPx = 0.3, int corners = 16) {
    PlateObservation o;
    o.found = true;
    o.rvec = cv::Vec3d(tiltDeg * CV_PI / 180.0, 0, 0);
    o.tvec = cv::Vec3d(0, 0, 0.5);
    o.corners = corners;
    o.markers = 12;
    o.reprojectionPx = reprojPx;
    o.coverage = 1.0;
    return o;
}

PlateObservation hidden() {
    PlateObservation o;
    o.reason = "no markers";
    return o;
}

TEST(PlateTracker, PlausiblePosesAreUsedAsTheyCome) {
    PlateTracker tracker;
    for (int k = 0; k < 10; ++k) {
        const TrackedPlate t = tracker.update(pose(0.5 * k), k / 30.0);  // 15°/s
        EXPECT_EQ(t.state, TrackedPlate::State::Fresh) << k << ": " << t.rejected;
    }
}

TEST(PlateTracker, AJumpNoPlateCanMakeIsRefusedAndTheLastPoseHeld) {
    PlateTracker tracker;
    tracker.update(pose(2.0), 0.0);
    const TrackedPlate t = tracker.update(pose(32.0), 1 / 30.0);  // 30° in 33 ms = 900°/s
    EXPECT_EQ(t.state, TrackedPlate::State::Held);
    EXPECT_EQ(t.rejected, "the plate cannot turn that fast");
    EXPECT_NEAR(t.pose.rvec[0], 2.0 * CV_PI / 180.0, 1e-12);
}

TEST(PlateTracker, ALargeReprojectionErrorIsRefused) {
    PlateTracker tracker;
    tracker.update(pose(2.0), 0.0);
    const TrackedPlate t = tracker.update(pose(2.0, 5.0), 1 / 30.0);
    EXPECT_EQ(t.state, TrackedPlate::State::Held);
    EXPECT_EQ(t.rejected, "reprojection error too large");
}

// A pose whose tilt its points leave in doubt by more than the limit is refused with the doubt
// and the limit; a pose within it is used. A jump no plate makes is still named as a jump first.
TEST(PlateTracker, APoseWhoseTiltIsInDoubtIsRefusedSayingByHowMuch) {
    PlateTracker tracker;
    PlateObservation sure = pose(2.0), doubtful = pose(2.2), markers = pose(2.2);
    sure.tiltSigmaDeg = 0.69;
    doubtful.tiltSigmaDeg = 1.24;
    markers.tiltSigmaDeg = 0.9;
    markers.fromMarkers = true;
    EXPECT_EQ(tracker.update(sure, 0.0).state, TrackedPlate::State::Fresh);
    const TrackedPlate t = tracker.update(doubtful, 1 / 30.0);
    EXPECT_EQ(t.state, TrackedPlate::State::Held);
    EXPECT_EQ(t.rejected,
              "the corners leave the tilt in doubt by 1.2° (a pose may leave 0.7°): the board is "
              "too small in the frame or too few of it is seen");
    EXPECT_NE(tracker.update(markers, 2 / 30.0)
                  .rejected.find("the markers leave the tilt in doubt by 0.9°"),
              std::string::npos);
    PlateObservation jump = pose(45.0);  // 43° in 0.1 s since the last good pose
    jump.tiltSigmaDeg = 2.0;
    EXPECT_EQ(tracker.update(jump, 3 / 30.0).rejected, "the plate cannot turn that fast");
    PlateObservation unknown = pose(2.0);
    unknown.tiltSigmaDeg = std::numeric_limits<double>::quiet_NaN();
    EXPECT_NE(tracker.update(unknown, 4 / 30.0).state, TrackedPlate::State::Fresh);
}

TEST(PlateTracker, AHiddenBoardIsHeldForABoundedTimeThenLost) {
    PlateTracker tracker;
    tracker.update(pose(3.0), 0.0);
    EXPECT_EQ(tracker.update(hidden(), 0.1).state, TrackedPlate::State::Held);
    EXPECT_EQ(tracker.update(hidden(), 0.2).state, TrackedPlate::State::Held);
    const TrackedPlate lost = tracker.update(hidden(), 0.25);
    EXPECT_EQ(lost.state, TrackedPlate::State::Lost);
    EXPECT_FALSE(lost.usable());
    EXPECT_EQ(lost.rejected, "no markers");
    // Seen again, at any angle: there is no last pose left to compare with.
    EXPECT_EQ(tracker.update(pose(20.0), 0.3).state, TrackedPlate::State::Fresh);
}

// The plate turns about its centre; the board's origin, a corner 12.7 cm away, swings with it.
// At 250°/s (within what the servos can do) the origin moves 0.55 m/s, over the 0.5 m/s gate:
// the gate must follow the plate's centre, which stays put.
TEST(PlateTracker, TheShiftGateFollowsThePlatesCentreNotTheBoardsCorner) {
    PlateTrackerSettings settings;
    settings.plateCentreInBoardM = {0.09, 0.09, 0.0};
    PlateTracker tracker(settings);
    const cv::Vec3d centreInCamera(0.0, 0.0, 0.5);
    auto turned = [&](double tiltDeg) {
        PlateObservation o = pose(0.0);
        // About the board's in-plane axis square to the centre → corner line: the whole lever.
        o.rvec = tiltDeg * CV_PI / 180.0 * cv::Vec3d(1, -1, 0) / std::sqrt(2.0);
        cv::Matx33d r;
        cv::Rodrigues(o.rvec, r);
        o.tvec = centreInCamera - r * cv::Vec3d(0.09, 0.09, 0.0);
        return o;
    };
    const double rateDegPerS = 250.0, dt = 1.0 / 30.0;
    for (int k = 0; k < 6; ++k) {
        const TrackedPlate t = tracker.update(turned(rateDegPerS * dt * k), dt * k);
        EXPECT_EQ(t.state, TrackedPlate::State::Fresh) << k << ": " << t.rejected;
    }
    // A gate on the board's origin would refuse it.
    const double originSpeed = cv::norm(turned(rateDegPerS * dt).tvec - turned(0.0).tvec) / dt;
    EXPECT_GT(originSpeed, 0.5);
}

// Corners bunched in one part of the board, or in a line, fix its tilt badly: refused with how
// much of the board they span, whether from corners or from the markers alone.
TEST(PlateTracker, APoseOfBunchedPointsIsRefusedSayingHowLittleTheySpan) {
    PlateTracker tracker;
    PlateObservation bunched = pose(0.0);
    bunched.coverage = 0.11;  // four corners of one square of the shipped board
    const TrackedPlate refused = tracker.update(bunched, 0.0);
    EXPECT_FALSE(refused.usable());
    EXPECT_EQ(refused.rejected,
              "the corners span 11 % of the board (a pose needs 20 %): too bunched or in a line "
              "to be sure of");
    PlateObservation markers = pose(0.0);
    markers.fromMarkers = true;
    markers.coverage = 0.15;
    EXPECT_NE(tracker.update(markers, 0.1).rejected.find("the markers span 15 %"),
              std::string::npos);
    PlateObservation spread = pose(0.0);
    spread.coverage = 0.25;
    EXPECT_EQ(tracker.update(spread, 0.2).state, TrackedPlate::State::Fresh);
}

TEST(PlateTracker, NothingBeforeTheFirstPoseIsLost) {
    PlateTracker tracker;
    EXPECT_EQ(tracker.update(hidden(), 0.0).state, TrackedPlate::State::Lost);
}

}  // namespace
}  // namespace ballplate::vision
