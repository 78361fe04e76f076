// The firmware link's figures, measured on the real firmware under simavr (simulated time):
//   build/bench/link_bench
// Targets (firmware issue): command-to-register latency ≤ 1 ms after the line's last byte,
// sustained setpoint rate ≥ 100 Hz at 115200 baud with zero drops.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "ballplate/link/firmware_link.hpp"
#include "simulated_uno.hpp"

namespace {

using namespace std::chrono_literals;
using ballplate::hil::SimulatedUno;
using ballplate::link::FirmwareLink;

double percentile(std::vector<double> v, double p) {
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(p * (v.size() - 1))];
}

std::array<double, 3> sweep(int k) {
    return {1000.0 + (k * 37) % 900, 1100.0 + (k * 53) % 900, 1200.0 + (k * 71) % 900};
}

void latency(SimulatedUno& uno, FirmwareLink& host) {
    std::vector<double> ms, i2cMs;
    for (int k = 0; k < 200; ++k) {
        if (!host.setPulses(sweep(k)).ok)
            continue;
        const auto changes = uno.pca().changes();
        ms.push_back((static_cast<double>(changes.back().cycle) - uno.lastRxCycle()) / 16e3);
        i2cMs.push_back((static_cast<double>(changes.back().cycle) - changes.back().startCycle) /
                        16e3);
    }
    std::printf("I2C transaction (START to STOP): median %.3f ms\n", percentile(i2cMs, 0.5));
    std::printf("firmware's own count, newline read to PCA9685 written: %s\n",
                host.request("STATUS").payload.c_str());
    std::printf(
        "latency, last byte in to PCA9685 STOP: median %.3f ms, p99 %.3f ms, max %.3f ms (%zu "
        "SETs)\n",
        percentile(ms, 0.5), percentile(ms, 0.99), percentile(ms, 1.0), ms.size());
}

void lockstepRate(SimulatedUno& uno, FirmwareLink& host) {
    const double start = uno.timeS();
    int sent = 0, answered = 0;
    while (uno.timeS() - start < 3.0) {
        ++sent;
        if (host.setPulses(sweep(sent)).ok)
            ++answered;
    }
    const double seconds = uno.timeS() - start;
    std::printf("lockstep SET then reply: %.0f Hz sustained, %d of %d answered ok (%d dropped)\n",
                answered / seconds, answered, sent, sent - answered);
}

void streamedRate(SimulatedUno& uno, FirmwareLink& host, double hz) {
    host.request("CLEAR");  // the pause after the previous phase let the watchdog fire
    const std::size_t before = uno.pca().changes().size();
    const auto startHealth = host.health();
    const int count = static_cast<int>(3 * hz);
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(1.0 / hz));
    auto next = std::chrono::steady_clock::now();
    for (int k = 0; k < count; ++k) {
        host.sendSetpoint(sweep(k));
        next += period;
        host.collectReplies(std::chrono::duration_cast<std::chrono::milliseconds>(
            next - std::chrono::steady_clock::now()));
    }
    host.collectReplies(200ms);
    const std::size_t applied = uno.pca().changes().size() - before;
    const auto ok = host.health().streamedOk - startHealth.streamedOk;
    const auto misses = host.health().misses - startHealth.misses;
    std::printf(
        "streamed at %.0f Hz for 3 s: %d sent, %llu answered ok, %zu applied, %llu missed, "
        "last round trip %.1f ms\n",
        hz, count, static_cast<unsigned long long>(ok), applied,
        static_cast<unsigned long long>(misses), 1000.0 * host.health().lastRoundTripS);
}

void size() {
    const std::string command = "avr-size " BALLPLATE_FIRMWARE_ELF;
    FILE* pipe = popen(command.c_str(), "r");
    char header[256], line[256];
    unsigned text = 0, data = 0, bss = 0;
    if (pipe && fgets(header, sizeof header, pipe) && fgets(line, sizeof line, pipe) &&
        std::sscanf(line, "%u %u %u", &text, &data, &bss) == 3) {
        std::printf(
            "firmware: flash %u of 32256 bytes (%.0f %%), static RAM %u of 2048 bytes (%.0f %%)\n",
            text + data, 100.0 * (text + data) / 32256, data + bss, 100.0 * (data + bss) / 2048);
    }
    if (pipe)
        pclose(pipe);
}

}  // namespace

int main() {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    FirmwareLink host(uno.portPath());
    std::printf("ballplate firmware %s on a simulated ATmega328P at 16 MHz, 115200 baud\n",
                host.banner().firmwareVersion.c_str());
    latency(uno, host);
    lockstepRate(uno, host);
    streamedRate(uno, host, 100.0);
    streamedRate(uno, host, 200.0);
    streamedRate(uno, host, 300.0);
    size();
    return 0;
}
