// What streaming a tick over UDP costs the loop, with and without a listener, beside the
// tick itself (about 0.6 ms of work per 33 ms frame): ./build/bench/telemetry_bench
#include <benchmark/benchmark.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>

#include "../pipeline/loop_fixture.hpp"
#include "ballplate/pipeline/telemetry_stream.hpp"

namespace {

using namespace ballplate::pipeline;
namespace asio = boost::asio;

LoopSnapshot aTick() {
    auto loop = testing_support::twinLoop();
    return testing_support::runTicks(*loop, LoopSettings{}, 3);
}

void BM_FormatTheJson(benchmark::State& state) {
    const LoopSnapshot tick = aTick();
    for (auto _ : state)
        benchmark::DoNotOptimize(telemetryJson(tick));
}
BENCHMARK(BM_FormatTheJson);

void BM_SendWithAListener(benchmark::State& state) {
    const LoopSnapshot tick = aTick();
    asio::io_context io;
    asio::ip::udp::socket listener(io, {asio::ip::make_address("127.0.0.1"), 0});
    listener.set_option(asio::socket_base::receive_buffer_size(1 << 20));
    TelemetryStream stream({"127.0.0.1", listener.local_endpoint().port()});
    char buffer[4096];
    for (auto _ : state) {
        stream.send(tick);
        boost::system::error_code error;
        listener.receive(asio::buffer(buffer), 0, error);  // keep the buffer from filling
    }
}
BENCHMARK(BM_SendWithAListener);

void BM_SendWithNobodyListening(benchmark::State& state) {
    const LoopSnapshot tick = aTick();
    asio::io_context io;
    unsigned short closed = 0;
    {
        asio::ip::udp::socket probe(io, {asio::ip::make_address("127.0.0.1"), 0});
        closed = probe.local_endpoint().port();
    }
    TelemetryStream stream({"127.0.0.1", closed});
    for (auto _ : state)
        stream.send(tick);
}
BENCHMARK(BM_SendWithNobodyListening);

void BM_OneLoopTickOnTheTwin(benchmark::State& state) {
    auto loop = testing_support::twinLoop();
    for (auto _ : state)
        benchmark::DoNotOptimize(loop->tick(LoopSettings{}));
}
BENCHMARK(BM_OneLoopTickOnTheTwin)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
