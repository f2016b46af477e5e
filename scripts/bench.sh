#!/usr/bin/env bash
# Runs every benchmark program of a build, then the throughput table (scripts/throughput.sh);
# JSON results and out/bench/throughput.md in OUT_DIR.
set -euo pipefail
build="${1:-build/release}"; out="${2:-out/bench}"
mkdir -p "$out"
for bin in "$build"/bench/*_bench; do
  [[ -x "$bin" ]] || continue
  name="$(basename "$bin")"
  echo "bench: $name" >&2
  "$bin" --benchmark_out="$out/$name.json" --benchmark_out_format=json
done
# The whole command line on the bundled clip at 1080p, 720p and 540p, file mode: the stream alone,
# Detect only and the whole pipeline (out/bench/throughput.md, quoted in docs/performance.md).
"$(dirname "$0")/throughput.sh" "$build" "$out"
echo "results in $out" >&2
