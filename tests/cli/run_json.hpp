#pragma once

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "../run_ballplate.hpp"

namespace ballplate::testing {

/// Runs the built `ballplate` with `arguments`, expects it to succeed, and parses what it
/// printed as JSON.
inline nlohmann::json runJson(const std::string& arguments) {
    const Outcome o = runBallplate(arguments);
    EXPECT_EQ(o.exitCode, 0) << o.out;
    return nlohmann::json::parse(o.out);
}

}  // namespace ballplate::testing
