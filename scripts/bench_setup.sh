# Sourced by scripts/throughput.sh and scripts/soak.sh: the set-up both share. Expects `build`
# and `out` set and a name for the progress lines as $1; sets `shared`, `doppel` and `work` (a
# scratch folder removed on exit) and builds the target both run with, from an A-pose photo, as
# $work/t.doppel.
shared="${DOPPEL_SHARED:-$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)/shared}"
doppel="$build/bin/doppel"
mkdir -p "$out"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
echo "$1: building the target from apose/iper_001_11_1_0000.jpg" >&2
"$doppel" build-target -q --input "$shared/data/real/apose/iper_001_11_1_0000.jpg" --out "$work/t.doppel" 2>/dev/null
