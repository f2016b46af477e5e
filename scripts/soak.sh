#!/usr/bin/env bash
# The soak: the bundled dance clip (1080p30, decoded once to y4m, as a camera delivers raw frames)
# played as a live camera, looped, through the whole pipeline with a target built from an A-pose
# photo, the live preset and retarget lookahead 15, for SECONDS; `doppel bench-latency
# --sample-every 10` samples resident memory, CPU (the process's and each stage's) and latency
# every 10 s (OUT/timeline_L15.csv, every frame's latency in OUT/timeline_L15_frames.csv, the
# chart OUT/timeline_L15.png). Then
# OUT/soak.md: resident growth after the first minute (the median of the last ten minutes' samples
# against that of the ten after the first minute), the p95 latency of the first and the last ten
# minutes, every drop by reason. Runs of 20 minutes and more are held to the checks
# (growth <= 5 MB, last p95 within 10 % of the first, every frame written or counted as dropped)
# and exit 1 if one fails; shorter ones (CI's 60 s) scale the windows to a third of the run each
# and only report.
# Usage: scripts/soak.sh SECONDS [BUILD_DIR] [OUT_DIR]   (default build/release out/soak)
set -euo pipefail
if (($# < 1)); then
  echo "usage: scripts/soak.sh SECONDS [BUILD_DIR] [OUT_DIR]" >&2
  exit 2
fi
seconds="$1"; build="${2:-build/release}"; out="${3:-out/soak}"
source "$(dirname "$0")/bench_setup.sh" soak
ffmpeg -v error -y -i "$shared/data/real/dance_1080p30.mp4" -f yuv4mpegpipe -pix_fmt yuv420p "$work/in.y4m"
echo "soak: ${seconds} s live at 1080p30, lookahead 15, sampled every 10 s" >&2
"$doppel" bench-latency -q -i "$work/in.y4m" --target "$work/t.doppel" --config "$(dirname "$0")/../configs/live.toml" \
  --fps 30 --seconds "$seconds" --lookahead 15 --sample-every 10 --report "$out"
python3 - "$out" "$seconds" <<'PY'
import csv, json, math, sys
out, seconds = sys.argv[1], float(sys.argv[2])
rows = list(csv.DictReader(open(f"{out}/timeline_L15.csv")))
frames = [(float(r["written_seconds"]), float(r["latency_ms"])) for r in csv.DictReader(open(f"{out}/timeline_L15_frames.csv"))]
run = json.load(open(f"{out}/latency.json"))["runs"][0]
held = seconds >= 1200
settle = 60.0 if held else seconds / 3   # "after the first minute"
window = 600.0 if held else seconds / 3  # "the first and the last ten minutes"

def p95(values):
    values = sorted(values)
    return values[max(1, math.ceil(0.95 * len(values))) - 1] if values else float("nan")

def median(values):
    values = sorted(values)
    return values[len(values) // 2] if values else float("nan")

# Growth is the trend, not the allocator's swings: the median resident size of the last window
# against that of the window starting after the first minute; the swings are reported apart.
rss = [(float(r["seconds"]), float(r["rss_mb"])) for r in rows]
end = max(t for t, _ in frames) if frames else 0.0
after = [m for t, m in rss if t >= settle]
early = median([m for t, m in rss if settle <= t <= settle + window])
late = median([m for t, m in rss if end - window < t <= end])
growth = late - early
first = p95([l for t, l in frames if t <= window])
last = p95([l for t, l in frames if t > end - window])
change = 100 * (last - first) / first if first > 0 else float("nan")
cpu = [float(r["cpu_percent"]) for r in rows if float(r["seconds"]) >= settle]
drops = ", ".join(f"{n} {why}" for why, n in run["drops"].items()) or "none"
checks = [("resident growth after the first minute <= 5 MB", growth <= 5),
          ("p95 of the last ten minutes within 10 % of the first ten's", abs(change) <= 10),
          ("every frame accounted for: offered = written + dropped", run["offered"] == run["kept"] + run["dropped"])]
lines = [f"# Soak: {seconds:.0f} s live, 1080p30, lookahead 15",
         "",
         f"- frames offered {run['offered']}, written {run['kept']}, dropped {run['dropped']} ({drops}); "
         f"output {run['output_fps']:.2f} fps; input restarts {run['input_restarts']}",
         f"- resident memory: median {early:.1f} MB over {settle:.0f}–{settle + window:.0f} s, {late:.1f} MB over "
         f"the last {window:.0f} s: growth {growth:+.1f} MB; {min(after) if after else float('nan'):.1f}–"
         f"{max(after) if after else float('nan'):.1f} MB after {settle:.0f} s (peak of the whole run "
         f"{run['peak_rss_mb']:.0f} MB)",
         f"- latency p95: {first:.1f} ms over the first {window:.0f} s, {last:.1f} ms over the last {window:.0f} s "
         f"({change:+.1f} %); whole run p50 {run['latency_ms']['p50']:.1f}, p95 {run['latency_ms']['p95']:.1f} ms",
         f"- CPU: {run['cpu_ms_per_frame']:.1f} ms a frame; {min(cpu) if cpu else 0:.0f}–{max(cpu) if cpu else 0:.0f} % "
         f"of a core per 10 s after {settle:.0f} s",
         "",
         "checks (held for runs of 20 min and more):" if held else
         f"checks (a {seconds:.0f} s run: windows of a third of it, reported only):"]
lines += [f"- {'pass' if ok else 'FAIL'}: {what}" for what, ok in checks]
open(f"{out}/soak.md", "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
sys.exit(0 if not held or all(ok for _, ok in checks) else 1)
PY
