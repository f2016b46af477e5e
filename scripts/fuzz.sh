#!/usr/bin/env bash
# Runs each libFuzzer binary in BUILD_DIR for SECONDS, starting from its checked-in corpus
# (copied to a scratch folder: by default new inputs found are not written into the repository).
#   scripts/fuzz.sh BUILD_DIR [SECONDS] [keep] [TARGET...]
# `keep` adds to tests/fuzz/corpus/<target>/ the inputs the run found that reach code the corpus
# does not (libFuzzer's -merge=1), keeping the named seeds; TARGETs limit the run to those binaries.
# Prints each target's executions and peak memory; a crash's input and log end the run with 1.
set -euo pipefail
build="$1"; seconds="${2:-60}"; keep="${3:-}"
targets=("${@:4}")
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
status=0
for bin in "$build"/tests/fuzz/*_fuzz; do
  [[ -x "$bin" ]] || continue
  name="$(basename "$bin")"
  if (( ${#targets[@]} )) && [[ ! " ${targets[*]} " =~ " $name " ]]; then continue; fi
  work="$(mktemp -d)"
  corpus="$here/tests/fuzz/corpus/$name"
  cp -r "$corpus/." "$work/" 2>/dev/null || true
  echo "fuzz: $name for ${seconds}s" >&2
  if ! "$bin" -max_total_time="$seconds" -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$work.crash-" \
      "$work" 2>"$work.log"; then
    tail -50 "$work.log" >&2
    ls "$work".crash-* >&2 2>/dev/null || true
    status=1
  else
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$work.log" >&2 || true
    if [[ "$keep" == keep ]]; then
      mkdir -p "$corpus"
      "$bin" -merge=1 -rss_limit_mb=2048 "$corpus" "$work" 2>/dev/null
      echo "fuzz: $name corpus kept: $(ls "$corpus" | wc -l) inputs" >&2
    fi
  fi
  rm -rf "$work" "$work.log"
done
exit $status
