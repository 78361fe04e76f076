#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace ballplate::testing {

/// What the built program did: its exit code and its stdout and stderr together.
struct Outcome {
    int exitCode = -1;
    std::string out;
};

/// Runs the built `ballplate` (BALLPLATE_EXE) with `arguments` as a shell command line, as an
/// operator would, with `environment` ("NAME=value …") before it.
inline Outcome runBallplate(const std::string& arguments, const std::string& environment = "") {
    const std::string command =
        environment + " " + std::string(BALLPLATE_EXE) + " " + arguments + " 2>&1";
    Outcome outcome;
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe)
        return outcome;
    std::array<char, 4096> buffer{};
    while (fgets(buffer.data(), buffer.size(), pipe))
        outcome.out += buffer.data();
    const int status = pclose(pipe);
    outcome.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return outcome;
}

}  // namespace ballplate::testing
