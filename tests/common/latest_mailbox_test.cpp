#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "ballplate/common/latest_mailbox.hpp"
#include "ballplate/control/pid_gains.hpp"

namespace ballplate {
namespace {

TEST(LatestMailbox, TheNewestValueWinsAndIsTakenOnce) {
    LatestMailbox<int> box;
    EXPECT_FALSE(box.take().has_value());
    box.post(1);
    box.post(2);
    box.post(3);
    EXPECT_EQ(box.take(), 3);
    EXPECT_FALSE(box.take().has_value());
    EXPECT_EQ(box.posted(), 3u);
}

// A fast writer and a slow reader: the reader only ever sees values in increasing order, never a
// stale one after a newer one, and the writer never blocks on it.
TEST(LatestMailbox, ASlowReaderNeverHoldsUpTheWriterOrSeesOldValues) {
    LatestMailbox<std::vector<int>> box;  // a value that tears if copied unguarded
    std::atomic<bool> done{false};
    std::thread writer([&] {
        for (int k = 1; k <= 200000; ++k)
            box.post(std::vector<int>(16, k));
        done = true;
    });
    int last = 0;
    int seen = 0;
    auto read = [&] {
        if (auto value = box.take()) {
            const int k = value->front();
            for (int v : *value)
                ASSERT_EQ(v, k);  // never half of one post and half of another
            ASSERT_GT(k, last);   // never an older value after a newer one
            last = k;
            ++seen;
        }
    };
    while (!done) {
        read();
        std::this_thread::sleep_for(std::chrono::microseconds(200));  // a slow reader
    }
    writer.join();
    read();
    EXPECT_EQ(last, 200000);  // it always ends with the newest value
    EXPECT_EQ(box.posted(), 200000u);
    EXPECT_LT(seen, 200000);  // most values were replaced before the reader came round
}

TEST(ParameterBox, TheLoopSeesWholeValues) {
    ParameterBox<control::ControllerGains> gains(control::defaultControllerGains());
    const control::ControllerGains first = gains.get();
    EXPECT_EQ(first.x.kpRadPerM, control::defaultControllerGains().x.kpRadPerM);
    control::ControllerGains changed = first;
    changed.x.kpRadPerM = 2.0;
    changed.y.kpRadPerM = 2.0;
    gains.set(changed);
    const control::ControllerGains second = gains.get();
    EXPECT_EQ(second.x.kpRadPerM, 2.0);
    EXPECT_EQ(second.y.kpRadPerM, 2.0);
}

TEST(ParameterBox, ConcurrentSetsNeverTearAValue) {
    struct Pair {
        long a = 0;
        long b = 0;  // always equal to a in any value set
    };
    ParameterBox<Pair> box(Pair{});
    std::atomic<bool> done{false};
    std::thread writer([&] {
        for (long k = 1; k <= 100000; ++k)
            box.set({k, k});
        done = true;
    });
    while (!done) {
        const Pair p = box.get();
        ASSERT_EQ(p.a, p.b);
    }
    writer.join();
    EXPECT_EQ(box.get().a, 100000);
}

}  // namespace
}  // namespace ballplate
