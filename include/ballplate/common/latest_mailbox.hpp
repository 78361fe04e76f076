#pragma once

#include <mutex>
#include <optional>
#include <utility>

namespace ballplate {

/// One slot between a producer and a consumer thread: the newest value wins, an unread older
/// one is simply replaced, so a slow reader (a GUI repainting every 40 ms) never makes the
/// writer (the control loop) wait or queue.
template <typename T>
class LatestMailbox {
  public:
    /// Leaves `value` for the reader, replacing anything it has not taken yet.
    void post(T value) {
        std::lock_guard<std::mutex> lock(mutex_);
        slot_ = std::move(value);
        ++posted_;
    }
    /// The newest value if one arrived since the last take.
    std::optional<T> take() {
        std::lock_guard<std::mutex> lock(mutex_);
        std::optional<T> value = std::move(slot_);
        slot_.reset();
        return value;
    }
    /// How many values were ever posted (taken or replaced).
    unsigned long long posted() const {
        std::lock_guard<std::mutex> lock(mutex_);
        return posted_;
    }

  private:
    mutable std::mutex mutex_;
    std::optional<T> slot_;
    unsigned long long posted_ = 0;
};

/// A parameter struct shared with the control loop: the GUI sets whole values, the loop copies
/// the current one once per tick, and neither ever sees half an update.
template <typename T>
class ParameterBox {
  public:
    explicit ParameterBox(T initial) : value_(std::move(initial)) {}

    /// Replaces the whole value.
    void set(T value) {
        std::lock_guard<std::mutex> lock(mutex_);
        value_ = std::move(value);
    }
    /// A copy of the current value.
    T get() const {
        std::lock_guard<std::mutex> lock(mutex_);
        return value_;
    }

  private:
    mutable std::mutex mutex_;
    T value_;
};

}  // namespace ballplate
