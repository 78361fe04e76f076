#pragma once

#include <QElapsedTimer>
#include <QtTest>

#include "../test_time.hpp"

namespace ballplate::gui::testing_support {

/// Runs the event loop until `done` or `seconds` (× the time scale) pass; returns `done()`.
template <typename Predicate>
bool spinUntil(Predicate done, double seconds) {
    QElapsedTimer timer;
    timer.start();
    while (!done() && timer.elapsed() < seconds * 1000 * ballplate::testing::timeScale())
        QTest::qWait(10);
    return done();
}

}  // namespace ballplate::gui::testing_support
