#pragma once

#include <algorithm>

#include <QElapsedTimer>
#include <QtTest>

#include "../test_time.hpp"

namespace ballplate::gui::testing_support {

/// Runs the event loop until `done` or `seconds` (at least 10, × the time scale) pass; returns
/// `done()`.
template <typename Predicate>
bool spinUntil(Predicate done, double seconds) {
    QElapsedTimer timer;
    timer.start();
    // A ceiling, not a measurement: it only ends a wait that will never succeed. At least 10 s,
    // since two CPU-bound jobs beside the suite slow the window's repaint by seconds.
    const double ceilingS = std::max(seconds, 10.0) * ballplate::testing::timeScale();
    while (!done() && timer.elapsed() < ceilingS * 1000)
        QTest::qWait(10);
    return done();
}

}  // namespace ballplate::gui::testing_support
