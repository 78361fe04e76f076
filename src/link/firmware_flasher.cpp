#include "ballplate/link/firmware_flasher.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "ballplate/link/firmware_link.hpp"
#include "ballplate/link/intel_hex.hpp"
#include "bp_protocol.h"

extern char** environ;

namespace ballplate::link {
namespace {

using Clock = std::chrono::steady_clock;

// avrdude gives up on a silent bootloader within seconds; this only bounds a hung one.
constexpr auto kAvrdudeLimit = std::chrono::seconds(180);

// An advisory lock on the port for the length of the upload, so the loop (in this process or
// another) cannot open it meanwhile; avrdude itself opens the port without locking.
class PortHold {
  public:
    explicit PortHold(const std::string& port) {
        fd_ = ::open(port.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
        if (fd_ < 0)
            throw FlashError(port + ": cannot open: " + std::strerror(errno));
        try {
            lockExclusively(fd_, port);
        } catch (const PortInUseError& e) {
            ::close(fd_);
            throw FlashError(e.what());
        }
    }
    ~PortHold() { ::close(fd_); }
    PortHold(const PortHold&) = delete;
    PortHold& operator=(const PortHold&) = delete;

  private:
    int fd_ = -1;
};

// Follows avrdude's progress bars as printed without a terminal: "Writing | " then one '#'
// per 2 %, then "Reading | " for the verification.
class ProgressParser {
  public:
    explicit ProgressParser(const std::function<void(const FlashProgress&)>& report)
        : report_(report) {}
    void feed(const std::string& text) {
        for (char c : text) {
            recent_ = (recent_ + c).substr(recent_.size() >= 16 ? 1 : 0);
            if (endsWith("Writing | ")) {
                start("writing");
            } else if (endsWith("Reading | ") && wrote_) {
                start("verifying");
            } else if (c == '#' && counting_) {
                report(++hashes_ / 50.0);
            } else if (c == '|') {
                counting_ = false;
            }
        }
    }

  private:
    bool endsWith(const char* tail) const {
        const std::size_t n = std::strlen(tail);
        return recent_.size() >= n && recent_.compare(recent_.size() - n, n, tail) == 0;
    }
    void start(const char* phase) {
        phase_ = phase;
        wrote_ = wrote_ || phase_ == "writing";
        counting_ = true;
        hashes_ = 0;
        report(0.0);
    }
    void report(double fraction) {
        if (report_)
            report_({phase_, std::min(fraction, 1.0)});
    }

    const std::function<void(const FlashProgress&)>& report_;
    std::string recent_, phase_;
    bool counting_ = false, wrote_ = false;
    int hashes_ = 0;
};

// Runs avrdude with its output captured; returns its exit status (127: could not be run).
int runAvrdude(const FlashRequest& request, ProgressParser& parser, std::string& log) {
    int pipeFds[2];
    if (::pipe2(pipeFds, O_CLOEXEC) != 0)
        throw FlashError(std::string("cannot make a pipe: ") + std::strerror(errno));
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, pipeFds[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, pipeFds[1], STDERR_FILENO);
    std::vector<std::string> args = avrdudeArguments(request);
    args.insert(args.begin(), request.avrdude);
    std::vector<char*> argv;
    for (std::string& a : args)
        argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    const int spawned =
        posix_spawnp(&pid, request.avrdude.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(pipeFds[1]);
    if (spawned != 0) {
        ::close(pipeFds[0]);
        return 127;
    }
    const auto deadline = Clock::now() + kAvrdudeLimit;
    char buffer[512];
    while (true) {
        pollfd p{pipeFds[0], POLLIN, 0};
        const int ready = ::poll(&p, 1, 200);
        if (ready > 0) {
            const ssize_t n = ::read(pipeFds[0], buffer, sizeof buffer);
            if (n <= 0)
                break;  // avrdude closed its output: it has ended
            const std::string text(buffer, static_cast<std::size_t>(n));
            log += text;
            parser.feed(text);
        } else if (ready < 0 && errno != EINTR) {
            break;
        }
        if (Clock::now() > deadline) {
            ::kill(pid, SIGKILL);
            log += "\n(ballplate: avrdude stopped after " + std::to_string(kAvrdudeLimit.count()) +
                   " s)\n";
            break;
        }
    }
    ::close(pipeFds[0]);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (WIFEXITED(status))
        return WEXITSTATUS(status);
    return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

// The last few lines of avrdude's output, which say why it failed.
std::string tail(const std::string& log, int lines) {
    std::size_t at = log.size();
    while (at > 0 && (log[at - 1] == '\n' || log[at - 1] == ' '))
        --at;
    std::size_t from = at;
    for (int seen = 0; from > 0; --from) {
        if (log[from - 1] == '\n' && ++seen == lines)
            break;
    }
    return log.substr(from, at - from);
}

}  // namespace

std::string shippedFirmwareVersion() {
    return BALLPLATE_FIRMWARE_VERSION;
}

int shippedProtocolVersion() {
    return BP_PROTOCOL_VERSION;
}

std::vector<std::string> avrdudeArguments(const FlashRequest& request) {
    std::vector<std::string> args{"-p", "atmega328p",
                                  "-c", "arduino",
                                  "-P", request.port,
                                  "-b", std::to_string(request.baud),
                                  "-D",  // the bootloader erases each page as it writes it
                                  "-U", "flash:w:" + request.hexPath + ":i"};
    if (request.syncAttempts > 0) {
        args.push_back("-x");
        args.push_back("attempts=" + std::to_string(request.syncAttempts));
    }
    return args;
}

FlashResult flashFirmware(const FlashRequest& request,
                          const std::function<void(const FlashProgress&)>& progress) {
    const auto started = Clock::now();
    FlashResult result;
    try {
        const HexImage image = loadIntelHex(request.hexPath);
        if (image.end() > kUnoProgramBytes) {
            throw FlashError(request.hexPath + ": the program ends at byte " +
                             std::to_string(image.end()) + ", over the Uno's " +
                             std::to_string(kUnoProgramBytes) + " (the rest is the bootloader)");
        }
        if (image.size() == 0)
            throw FlashError(request.hexPath + ": no program in it");
        result.bytes = image.size();
    } catch (const HexError& e) {
        throw FlashError(e.what());
    }
    {
        const PortHold hold(request.port);
        ProgressParser parser(progress);
        const int status = runAvrdude(request, parser, result.log);
        if (status == 127) {
            throw FlashError("cannot run " + request.avrdude +
                             " (install Debian's avrdude package: apt install avrdude)");
        }
        if (status != 0) {
            throw FlashError("avrdude failed (exit " + std::to_string(status) +
                             "): " + tail(result.log, 3) +
                             "\n(no answer usually means another board, a wrong --baud, or a "
                             "bootloader that is not running: press the Uno's reset and retry)");
        }
    }
    try {
        FirmwareLink link(request.port, request.bannerWait);
        result.firmwareVersion = link.banner().firmwareVersion;
        result.protocolVersion = link.banner().protocolVersion;
    } catch (const LinkError& e) {
        throw FlashError(std::string("flashed, but the new firmware does not answer: ") + e.what());
    }
    if (!request.expectedVersion.empty() && result.firmwareVersion != request.expectedVersion) {
        throw FlashError("flashed, but the board reports firmware " + result.firmwareVersion +
                         ", not " + request.expectedVersion + " (was it the right hex?)");
    }
    result.seconds = std::chrono::duration<double>(Clock::now() - started).count();
    return result;
}

}  // namespace ballplate::link
