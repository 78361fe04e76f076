#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace ballplate {

/// A value or the reason it could not be produced; the caller must look before using it.
template <typename T>
class Result {
  public:
    /// A successful result holding `value`.
    static Result success(T value) { return Result(std::move(value), {}); }
    /// A failed result with a human-readable reason.
    static Result failure(std::string reason) { return Result(std::nullopt, std::move(reason)); }

    /// True when a value is present.
    bool ok() const { return value_.has_value(); }
    explicit operator bool() const { return ok(); }

    /// The value; throws std::logic_error if there is none (a programming error).
    const T& value() const {
        if (!value_)
            throw std::logic_error("Result::value() on failure: " + error_);
        return *value_;
    }
    /// The reason for failure (empty on success).
    const std::string& error() const { return error_; }

  private:
    Result(std::optional<T> value, std::string error)
        : value_(std::move(value)), error_(std::move(error)) {}

    std::optional<T> value_;
    std::string error_;
};

}  // namespace ballplate
