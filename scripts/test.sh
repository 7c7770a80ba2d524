#!/usr/bin/env bash
# Runs the whole test suite of a build made by scripts/setup.sh. Tests that need the sample
# data read TRACKGRASP_TEST_DATA (default: ../shared/data next to the checkout, if present).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -z "${TRACKGRASP_TEST_DATA:-}" ] && [ -d ../shared/data ]; then
  export TRACKGRASP_TEST_DATA="$(cd ../shared/data && pwd)"
fi
ctest --test-dir build --output-on-failure -j "$(nproc)" "$@"
