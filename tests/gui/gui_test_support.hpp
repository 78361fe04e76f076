#pragma once

#include <QElapsedTimer>
#include <QtTest>

namespace ballplate::gui::testing_support {

/// Runs the event loop until `done` or `seconds` pass; returns `done()`.
template <typename Predicate>
bool spinUntil(Predicate done, double seconds) {
    QElapsedTimer timer;
    timer.start();
    while (!done() && timer.elapsed() < seconds * 1000)
        QTest::qWait(10);
    return done();
}

}  // namespace ballplate::gui::testing_support
