#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace ballplate::hil {

/// What the built program did: its exit code and its stdout and stderr together.
struct Outcome {
    int exitCode = -1;
    std::string out;
};

/// Runs the built `ballplate` with `arguments` (a shell command line), as an operator would.
inline Outcome ballplate(const std::string& arguments) {
    Outcome o;
    FILE* pipe = popen((std::string(BALLPLATE_EXE) + " " + arguments + " 2>&1").c_str(), "r");
    std::array<char, 4096> buffer{};
    while (fgets(buffer.data(), buffer.size(), pipe))
        o.out += buffer.data();
    const int status = pclose(pipe);
    o.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return o;
}

}  // namespace ballplate::hil
