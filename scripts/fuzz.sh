#!/usr/bin/env bash
# Runs each libFuzzer binary in BUILD_DIR for SECONDS, starting from its checked-in corpus
# (copied to a scratch folder: by default new inputs found are not written into the repository).
#   scripts/fuzz.sh BUILD_DIR [SECONDS] [keep] [TARGET...]
# `keep` adds to tests/fuzz/corpus/<target>/ the inputs the run found that reach code the corpus
# does not (libFuzzer's -merge=1), keeping the named seeds; TARGETs limit the run to those binaries.
# FUZZ_JOBS targets run at once (default: one per core; each target is one process, so each still
# gets its SECONDS of a whole core). Prints each target's executions and peak memory when it ends;
# a crash's input and log end the run with 1.
set -euo pipefail
build="$1"; seconds="${2:-60}"; keep="${3:-}"
targets=("${@:4}")
jobs="${FUZZ_JOBS:-$(nproc)}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

# One target's run; its report goes to stderr in one piece so parallel runs do not interleave.
fuzz_one() {
  local bin="$1" name work corpus report status=0
  name="$(basename "$bin")"
  work="$(mktemp -d)"
  corpus="$here/tests/fuzz/corpus/$name"
  cp -r "$corpus/." "$work/" 2>/dev/null || true
  if ! "$bin" -max_total_time="$seconds" -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$work.crash-" \
      "$work" 2>"$work.log"; then
    report="$(tail -50 "$work.log"; ls "$work".crash-* 2>/dev/null || true)"
    status=1
  else
    report="$(grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$work.log" || true)"
    if [[ "$keep" == keep ]]; then
      mkdir -p "$corpus"
      "$bin" -merge=1 -rss_limit_mb=2048 "$corpus" "$work" 2>/dev/null
      report+=$'\n'"fuzz: $name corpus kept: $(ls "$corpus" | wc -l) inputs"
    fi
    rm -rf "$work"
  fi
  rm -f "$work.log"
  printf 'fuzz: %s for %ss %s\n%s\n' "$name" "$seconds" "$( ((status)) && echo FAILED || echo ok)" "$report" >&2
  return $status
}

status=0
running=0
for bin in "$build"/tests/fuzz/*_fuzz; do
  [[ -x "$bin" ]] || continue
  name="$(basename "$bin")"
  if (( ${#targets[@]} )) && [[ ! " ${targets[*]} " =~ " $name " ]]; then continue; fi
  if (( running >= jobs )); then
    wait -n || status=1
    running=$((running - 1))
  fi
  fuzz_one "$bin" &
  running=$((running + 1))
done
while (( running > 0 )); do
  wait -n || status=1
  running=$((running - 1))
done
exit $status
