#!/usr/bin/env bash
# Throughput of the whole command line, file mode (y4m -> null, nothing dropped), in one run: the
# bundled 1080p30 dance clip decoded once to y4m at each height, then `doppel run` three ways —
# no stages (the stream alone), Detect only (the default stages), and the whole pipeline with a
# target built from an A-pose photo — so the two floors are measured beside the full figure.
# Then, live, the same clip played as a 30 fps camera for LIVE_SECONDS (default 60) through
# `doppel bench-latency --config configs/live.toml`: at retarget lookahead 15, and causal (every
# lookahead 0). Writes OUT_DIR/throughput.md and OUT_DIR/live.md (the tables docs/performance.md
# quotes), each run's stats JSON and each live report folder.
# Usage: scripts/throughput.sh [BUILD_DIR] [OUT_DIR] [HEIGHTS...]   (default build/release out/bench 1080 720 540)
set -euo pipefail
build="${1:-build/release}"; out="${2:-out/bench}"
if (($# > 2)); then heights=("${@:3}"); else heights=(1080 720 540); fi
source "$(dirname "$0")/bench_setup.sh" throughput
table="$out/throughput.md" live="$out/live.md"
live_seconds="${LIVE_SECONDS:-60}"
preset="$(dirname "$0")/../configs/live.toml"
{
  echo "| height | setting | kept % | dropped | output fps | p50 ms | p95 ms | CPU ms/frame | peak RSS MB | stage CPU ms/frame | live |"
  echo "|---|---|---:|---:|---:|---:|---:|---:|---:|---|---|"
} >"$live"
{
  echo "| height | mode | fps | CPU ms/frame | peak RSS MB | stage CPU ms/frame |"
  echo "|---|---|---:|---:|---:|---|"
} >"$table"
for h in "${heights[@]}"; do
  ffmpeg -v error -y -i "$shared/data/real/dance_1080p30.mp4" -vf "scale=-2:$h" -f yuv4mpegpipe -pix_fmt yuv420p "$work/in.y4m"
  for mode in stream detect full; do
    case $mode in
      stream) args=(--set run.detect=false) ;;
      detect) args=() ;;
      full) args=(--target "$work/t.doppel") ;;
    esac
    echo "throughput: ${h}p $mode" >&2
    json="$out/throughput_${h}p_$mode.json"
    "$doppel" run -q -i "$work/in.y4m" -o null "${args[@]}" --stats-json "$json"
    python3 - "$json" "$h" "$mode" >>"$table" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
stages = ", ".join(f"{s['name']} {s['cpu_ms_per_frame']:.1f}" for s in j["stages"])
print(f"| {sys.argv[2]}p | {sys.argv[3]} | {j['fps']:.1f} | {j['cpu_ms_per_frame']:.1f} | {j['peak_rss_mb']:.0f} | {stages} |")
EOF
  done
  for setting in L15 causal; do
    case $setting in
      L15) args=(--lookahead 15) ;;
      causal) args=(--lookahead 0 --set fit.smoothing_lookahead=0) ;;
    esac
    echo "throughput: ${h}p live, $setting, ${live_seconds} s" >&2
    report="$out/live_${h}p_$setting"
    "$doppel" bench-latency -q -i "$work/in.y4m" --target "$work/t.doppel" --config "$preset" --fps 30 \
      --seconds "$live_seconds" "${args[@]}" --report "$report"
    python3 - "$report/latency.json" "$h" "$setting" >>"$live" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))["runs"][0]
stages = ", ".join(f"{s['name']} {s['cpu_ms_per_frame']:.1f}" for s in r["stats"]["stages"])
lat = r["latency_ms"]
print(f"| {sys.argv[2]}p | {sys.argv[3]} | {100 * r['kept_fraction']:.1f} | {r['dropped']} | {r['output_fps']:.2f} | "
      f"{lat['p50']:.0f} | {lat['p95']:.0f} | {r['cpu_ms_per_frame']:.1f} | {r['peak_rss_mb']:.0f} | {stages} | "
      f"{'yes' if r['live'] else 'no'} |")
EOF
  done
done
cat "$table" "$live"
