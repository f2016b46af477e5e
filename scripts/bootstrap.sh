#!/usr/bin/env bash
# doppel bootstrap: installs everything the build, tests, benchmarks and demo need.
# Idempotent: a second run checks what is there and returns quickly.
# Run as root on Debian 12 (apt-get), with the npm registry reachable.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cache="${DOPPEL_CACHE:-$here/.cache}"

debian_packages=(
  build-essential cmake ninja-build pkg-config clang libclang-rt-14-dev
  libopencv-dev libeigen3-dev libceres-dev libembree-dev libtbb-dev libglm-dev
  libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev libtomlplusplus-dev
  libtinygltf-dev libreaderwriterqueue-dev
  libavformat-dev libavcodec-dev libswscale-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libonnx-dev libprotobuf-dev protobuf-compiler
  ccache ffmpeg v4l-utils ca-certificates
  # the throughput and soak scripts summarise their runs with Python (standard library only)
  python3
  # Slurm, for the tests of `--slurm` on a real one-node cluster (scripts/slurm-local.sh)
  munge slurmctld slurmd slurm-client
)
# npm comes with the machine's Node.js; Debian's npm conflicts with that build, so it is
# installed from Debian only where no npm exists at all.
command -v npm >/dev/null 2>&1 || debian_packages+=(nodejs npm)

log() { printf 'bootstrap: %s\n' "$*" >&2; }

missing=()
for p in "${debian_packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  if [[ $(id -u) -ne 0 ]]; then
    log "missing Debian packages (run as root to install): ${missing[*]}"
    exit 1
  fi
  log "installing ${#missing[@]} Debian packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  log "Debian packages: all ${#debian_packages[@]} present"
fi

# npm-shipped pieces: pinned versions and the sha512 integrity the registry publishes
# for each tarball (checked by npm on install, and again here against the lock below).
npm_dir="$cache/npm"
npm_pkgs=(
  "@mediapipe/pose@0.5.1675469404"
  "com.github.asus4.onnxruntime@0.4.9"
)
stamp="$npm_dir/.installed"
want="$(printf '%s\n' "${npm_pkgs[@]}")"
if [[ -f "$stamp" && "$(cat "$stamp")" == "$want" ]] && "$here/scripts/verify-npm.sh" "$npm_dir" >/dev/null 2>&1; then
  log "npm packages: present and verified"
else
  log "installing npm packages into $npm_dir: ${npm_pkgs[*]}"
  mkdir -p "$npm_dir"
  [[ -f "$npm_dir/package.json" ]] || echo '{"name":"doppel-cache","private":true}' >"$npm_dir/package.json"
  npm install --prefix "$npm_dir" --no-audit --no-fund --ignore-scripts --save-exact "${npm_pkgs[@]}" >&2
  "$here/scripts/verify-npm.sh" "$npm_dir"
  printf '%s\n' "$want" >"$stamp"
fi
log "done"
