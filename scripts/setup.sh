#!/usr/bin/env bash
# One-step set-up on a fresh Debian 12 machine: install every Debian package the project uses,
# then configure and build Release into build/. Re-running it is cheap (apt and ninja skip
# what is already done). Run as root or with sudo available.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libopencv-dev          # images, video, the OpenCV benchmark peer, calibration
  libeigen3-dev          # geometry
  libtbb-dev             # threads
  libhwy-dev             # Google Highway SIMD with runtime dispatch
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libyaml-cpp-dev
  libssl-dev             # SHA-256 of the scenarios a sweep ran (provenance)
  libosmesa6-dev libegl-dev   # off-screen rendering (render module)
  gnuplot-nox            # plots from the CSVs the commands write
  xvfb xauth             # `trackgrasp sim --view` under a virtual display (its test, headless CI)
  clang libclang-rt-14-dev clang-format  # scripts/sanitize.sh: ASan/UBSan + libFuzzer; formatting
  python3                # .ci/run reads the benchmark JSON
  python3-yaml           # scripts/first_sight_table.py reads the scenario files
  slurm-wlm munge        # tests/slurm: a real single-node Slurm runs a sweep's job array
  liburdfdom-dev libkdl-parser-dev  # tests/interop: the URDF export read back by urdfdom, KDL
  libzstd-dev            # the MCAP recording's chunks (`trackgrasp sim --record`)
  libhalide14-0-dev      # the Halide peer of `trackgrasp bench pipe` (optional: built when found)
)
# Node.js and npm run the MCAP recording's independent reader (tests/interop/read_mcap.mjs);
# Debian's packages only where the machine has no npm of its own (a NodeSource nodejs bundles
# npm and conflicts with Debian's npm package).
command -v npm > /dev/null 2>&1 || PACKAGES+=(nodejs npm)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# The reader's npm packages (@mcap/core, fzstd), at the versions package-lock.json pins.
npm ci --prefix tests/interop/node --no-audit --no-fund --loglevel=error

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)"
echo "setup: built into build/ (CLI: build/apps/trackgrasp/trackgrasp)"
