#!/usr/bin/env bash
# Builds the protocol fuzzers with clang (the parser instrumented too), seeds them with valid
# lines from tests/protocol/corpus, runs each for SECONDS (default 60) and prints the edges
# covered. Usage: bash tools/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
build=build-fuzz
mkdir -p "$build"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_COMPILER=clang++ -DBALLPLATE_FUZZ=ON > "$build/configure.log"
cmake --build "$build" --target protocol_fuzz sealed_line_fuzz
for harness in protocol_fuzz:lines sealed_line_fuzz:bodies; do
  name="${harness%%:*}"
  seeds="tests/protocol/corpus/${harness##*:}"
  corpus="$build/corpus-$name"
  mkdir -p "$corpus"
  # The first line libFuzzer prints after loading the seeds ("INITED cov: N") is what the
  # valid lines alone reach; the last is what the run reached.
  "$build/tests/$name" -max_total_time="$seconds" -print_final_stats=1 "$corpus" "$seeds" \
    > "$build/$name.log" 2>&1
  inited=$(grep -m1 -o 'INITED cov: [0-9]*' "$build/$name.log" | grep -o '[0-9]*$')
  final=$(grep -o 'cov: [0-9]*' "$build/$name.log" | tail -1 | grep -o '[0-9]*$')
  runs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$build/$name.log" | grep -o '[0-9]*$')
  echo "$name: $runs runs in ${seconds} s; edges covered: ${inited} by the seeds, ${final} at the end"
done
