#!/usr/bin/env bash
# One sanitizer build for CI (issue 7): the module test suites under AddressSanitizer +
# UndefinedBehaviorSanitizer, and the libFuzzer targets (fuzz/) run for a bounded time each.
#
#   bash scripts/sanitize.sh                    # configure + build build-san, run, report
#   FUZZ_SECONDS=300 bash scripts/sanitize.sh   # longer fuzzing
#   SUITES="core control" FUZZ_TARGETS=fuzz_rig bash scripts/sanitize.sh
#
# Build: clang, -DTRACKGRASP_SANITIZE=address,undefined -DTRACKGRASP_FUZZ=ON (the libraries
# also carry libFuzzer's coverage, -fsanitize=fuzzer-no-link), RelWithDebInfo, no benchmarks,
# no Halide peer (bench code whose JIT-compiled pipelines no sanitizer sees into; the Release
# suite checks it bit-exact).
# Tests: every <suite>_quick_tests binary (less the tests <SUITE>_FILTER leaves out, below),
# TEST_PARALLEL suites at a time, with LeakSanitizer on (detect_leaks=1); the suites
# that load Mesa (render, sim) use scripts/lsan.supp for the leaks inside libOSMesa (the file
# says what that may hide). UBSan halts on the first report. Any failed test or sanitizer
# report fails the script.
# Fuzzing: each target on a copy of fuzz/corpus/<target>/ for FUZZ_SECONDS, FUZZ_PARALLEL at a
# time, after re-running every input in fuzz/regressions/<target>/; a crash, leak, timeout
# (> 10 s an input) or an input over 2 GB of RSS fails the script, and the input is kept in
# build-san/fuzz-artifacts/<target>/.
# Report: build-san/fuzz_report.md (tests, reports and executions per suite and target, the
# wall time); logs in build-san/sanitize-logs/.
set -euo pipefail
cd "$(dirname "$0")/.."

BUILD_DIR=${BUILD_DIR:-build-san}
JOBS=${JOBS:-2}
FUZZ_SECONDS=${FUZZ_SECONDS:-45}
FUZZ_PARALLEL=${FUZZ_PARALLEL:-2}
SUITES=${SUITES:-"core world control tracking pipe_emu render sim"}
FUZZ_TARGETS=${FUZZ_TARGETS-"fuzz_scenario fuzz_rig fuzz_measurement_csv fuzz_packet"}  # "": none
# Tests left out of the sanitized suites to keep CI inside 30 minutes (about 10 of the 18 min
# these suites took under ASan on a slow day, docs/reliability.md "In CI"). Each runs code that
# tests kept here also run, on more seeds, frames, speeds or sizes; the Release suite
# (scripts/test.sh) runs them all. "*" for a suite runs everything.
#   pipe_emu: the accuracy sweep over speeds and directions, the latency shift per stage, the
#     fused backend at 2048 px and per parameter at every size, the histogram on many random
#     arrays, the threshold LUT over every threshold, the allocation count over many cycles.
#   sim: the three 10-20-seed closed-loop statistics, the stall-and-retry fault run, the
#     filter-evaluation grid and its XY plot's two runs, the second arm-mask run (the first
#     stays), the kept-and-resumed and the provenance sweeps (the threads-vs-order sweep stays),
#     the render-mode bias calibration lap, every filter on the figure-eight and open paths,
#     every shipped layout's closed loop, the host's rendered stereo calibration (its error-path
#     test stays).
#   apps: the quick bench of every mode, the byte-identical CSV of every pipe backend, the
#     Slurm script's stand-in run and the SIGTERM-and-resume run (the SIGINT run stays).
#   tracking: `local` on two noisy 20 s circles beside ctrv (its other tests stay).
TRACKING_FILTER=${TRACKING_FILTER:-"-LocalPathFilter.NoisyTracksAndReportsItsUncertainty"}
PIPE_EMU_FILTER=${PIPE_EMU_FILTER:-"-PipeEmulatorAccuracy.CentroidFollowsATexturedBlockAtSeveralSpeedsAndDirections:PipeEmulatorLatency.ChangingOneStageLatencyShiftsTheOutputByThatAmount:FusedBackend.EqualsScalarAt2048SquareForAFewParameterSets:FusedBackend.EqualsScalarWhenEachParameterVariesAloneAtEverySize:SimdKernels.HistogramEqualsScalarOnRampImagesRandomValuesAndShortBinArrays:FusedBackend.ThresholdFoldedIntoTheLutMatchesForEveryThresholdAndManyGains:PipeEmulatorHotPath.StepAllocatesNothingAfterConstruction"}
SIM_FILTER=${SIM_FILTER:-"-ArmRunModelVision.WithoutTheQ6RoomGateLimitHalfTurnsSpoilGrasps:ArmRunModelVision.TheClosedLoopInterceptGraspsMoreSeedsThanTheOpenLoop:ArmRunModelVision.TheJawsNeverSwingHalfATurnDuringAGrasp:Faults.AStallDuringTheInterceptAbortsItAndTheRetryGraspsWithoutAViolation:FilterEval.RowsCoverTheGridInOrderAndAreDeterministic:RenderVisionArmMask.WithoutAWindowTheMaskKeepsTheFollowingGripperOut:Sweep.AKeptSweepStoppedAndResumedGivesTheSameResults:Sweep.ProvenanceIsRecordedAndADifferentOneIsRefused:BiasSynthesis.TheCalibrationLapTakesTheRenderedPointsRepeatingErrorAway:BiasSynthesis.ForASlowTrainTheHonestSetCorrectsBetterThanCoverageSamples:FilterEvalAnyTrack.FigureEightClothoidAndOpenPathGiveFiniteErrorsForEveryFilter:Paths.EveryShippedLayoutIsInReachAndTheTimeToClosureIsRecorded:HostCalibration.CalibratesTheTrueCamerasFromRenderedBoardsToAFewMillimetres:FilterEval.TheXyPlotGivesEachFilterItsColourAndLeavesOutTheOmittedOnes"}
APPS_FILTER=${APPS_FILTER:-"-BenchSimCli.QuickRunReportsEveryModeAgainstItsTarget:PipeCli.SameInputGivesByteIdenticalCsvOnEveryBackend:SweepCli.SlurmScriptSubmitsAnArrayAndAMergeThatDependsOnIt:SweepCli.SigtermStopsLikeSigintAndResumeFinishesTheSweep"}
# Suites run this many at a time (most tests are single-threaded; the longest suites go first).
TEST_PARALLEL=${TEST_PARALLEL:-2}
if [ -z "${TRACKGRASP_TEST_DATA:-}" ] && [ -d ../shared/data ]; then
  export TRACKGRASP_TEST_DATA="$(cd ../shared/data && pwd)"
fi

t0=$(date +%s)
logs="$BUILD_DIR/sanitize-logs"

echo "sanitize: configure $BUILD_DIR (clang, address+undefined, fuzz)"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_CXX_COMPILER=clang++ \
      -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTRACKGRASP_SANITIZE=address,undefined \
      -DTRACKGRASP_FUZZ=ON -DTRACKGRASP_WERROR=OFF -DBUILD_BENCHMARKS=OFF \
      -DTRACKGRASP_WITH_HALIDE=OFF > /dev/null
# A suite's binary: <suite>_quick_tests; "apps" is apps_tests (the CLI's tests: they run the
# sanitized `trackgrasp` itself, as a subprocess that inherits ASAN_OPTIONS and LSAN_OPTIONS).
suite_bin() { if [ "$1" = apps ]; then echo apps_tests; else echo "${1}_quick_tests"; fi; }
targets=()
for s in $SUITES; do targets+=("$(suite_bin "$s")"); done
for f in $FUZZ_TARGETS; do targets+=("$f"); done
echo "sanitize: build ${targets[*]}"
cmake --build "$BUILD_DIR" -j "$JOBS" --target "${targets[@]}"
t_built=$(date +%s)
rm -rf "$logs" "$BUILD_DIR/fuzz-work" "$BUILD_DIR/fuzz-artifacts"
mkdir -p "$logs"

export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export OPENCV_LOG_LEVEL=SILENT  # OpenCV's parse-error log lines would drown the fuzz logs
# Sanitizer reports in a log: ASan/LSan errors and UBSan's "runtime error:" lines.
reports_in() { grep -cE "ERROR: (AddressSanitizer|LeakSanitizer)|runtime error:" "$1" || true; }

# in_parallel N FUNCTION ITEM...: FUNCTION ITEM for every item, N at a time, in the background;
# returns when all have ended (each reports through its files, not its exit status).
in_parallel() {
  local n=$1 fn=$2 running=0 item
  shift 2
  for item in "$@"; do
    "$fn" "$item" &
    running=$((running + 1))
    if [ "$running" -ge "$n" ]; then
      wait -n || true
      running=$((running - 1))
    fi
  done
  wait
}

# One suite: its binary under ASan + UBSan with LeakSanitizer, the filter above; writes its
# report row to $logs/<binary>.row and its status line to $logs/<binary>.status.
run_suite() {
  local s=$1 name bin log opts lsan="" supp="" filter="*" var
  name=$(suite_bin "$s")
  bin="$BUILD_DIR/tests/$name"
  log="$logs/$name.log"
  opts="detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1"
  var="$(tr 'a-z' 'A-Z' <<< "$s")_FILTER"
  if [ -n "${!var:-}" ] && [ "${!var}" != "*" ]; then
    filter="${!var}"
    supp=" ($(tr -cd ':' <<< "$filter" | wc -c | awk '{print $1 + 1}') longest tests left out: $var)"
  fi
  case "$s" in render | sim)
    lsan="suppressions=$PWD/scripts/lsan.supp"
    supp+=" (leaks inside libOSMesa suppressed: scripts/lsan.supp)" ;;
  apps)
    lsan="suppressions=$PWD/scripts/lsan_apps.supp"
    opts+=":suppressions=$PWD/scripts/asan_apps.supp"
    supp+=" (third-party: leaks in OSMesa and Qt/xcb/fontconfig/D-Bus, scripts/lsan_apps.supp; libxkbcommon-x11's strndup overread, scripts/asan_apps.supp)" ;;
  esac
  local ts te rc=0 passed failed_tests skipped reports status=ok
  ts=$(date +%s)
  ASAN_OPTIONS="$opts" LSAN_OPTIONS="$lsan" "$bin" --gtest_color=no --gtest_filter="$filter" > "$log" 2>&1 ||
    rc=$?
  te=$(date +%s)
  passed=$(sed -nE 's/^\[  PASSED  \] ([0-9]+) tests?.*/\1/p' "$log" | tail -1)
  failed_tests=$(sed -nE 's/^\[  FAILED  \] ([0-9]+) tests?, listed below.*/\1/p' "$log" | tail -1)
  skipped=$(sed -nE 's/^\[  SKIPPED \] ([0-9]+) tests?, listed below.*/\1/p' "$log" | tail -1)
  reports=$(reports_in "$log")
  if [ "$rc" -ne 0 ] || [ "$reports" -ne 0 ]; then status="FAILED (exit $rc)"; fi
  printf 'sanitize: %-22s %s: %s passed, %s failed, %s skipped, %s sanitizer reports, %ss\n' \
    "$name" "$status" "${passed:-0}" "${failed_tests:-0}" "${skipped:-0}" "$reports" \
    "$((te - ts))" | tee "$logs/$name.status"
  echo "| $name | ${passed:-0} | ${failed_tests:-0} | ${skipped:-0} | $reports | $((te - ts)) | $status$supp |" \
    > "$logs/$name.row"
}

# Longest suites first, TEST_PARALLEL at a time.
order=""
for s in sim pipe_emu apps; do case " $SUITES " in *" $s "*) order+=" $s" ;; esac; done
for s in $SUITES; do case " sim pipe_emu apps " in *" $s "*) ;; *) order+=" $s" ;; esac; done
in_parallel "$TEST_PARALLEL" run_suite $order
failed=0
rows_tests=""
for s in $SUITES; do
  name=$(suite_bin "$s")
  row=$(cat "$logs/$name.row" 2>/dev/null || echo "| $name | 0 | 0 | 0 | 0 | 0 | FAILED (no result) |")
  case "$row" in *"| ok"*) ;; *) failed=1 ;; esac
  rows_tests+="$row"$'\n'
done
t_tests=$(date +%s)

# One fuzz target: its regression inputs once each, then FUZZ_SECONDS on a copy of its corpus.
fuzz_one() {
  local t=$1 bin="$BUILD_DIR/fuzz/$1" work="$BUILD_DIR/fuzz-work/$1"
  local art="$BUILD_DIR/fuzz-artifacts/$1/" log="$logs/$1.log" rc=0
  mkdir -p "$work" "$art"
  cp fuzz/corpus/"$t"/* "$work"/
  export ASAN_OPTIONS="detect_leaks=1"
  if compgen -G "fuzz/regressions/$t/*" > /dev/null; then
    "$bin" -artifact_prefix="$art" fuzz/regressions/"$t"/* > "$logs/$t.regressions.log" 2>&1 ||
      rc=$?
  fi
  "$bin" -max_total_time="$FUZZ_SECONDS" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$art" "$work" > "$log" 2>&1 || rc=$?
  echo "$rc" > "$logs/$t.rc"
}

in_parallel "$FUZZ_PARALLEL" fuzz_one $FUZZ_TARGETS
t_fuzz=$(date +%s)

rows_fuzz=""
for t in $FUZZ_TARGETS; do
  log="$logs/$t.log"
  rc=$(cat "$logs/$t.rc" 2>/dev/null || echo 1)
  execs=$(sed -nE 's/^stat::number_of_executed_units: *([0-9]+).*/\1/p' "$log" | tail -1)
  secs=$(sed -nE 's/^Done [0-9]+ runs in ([0-9]+) second.*/\1/p' "$log" | tail -1)
  final=$(grep -E "^#[0-9]+[[:space:]]+DONE" "$log" | tail -1 | sed 's/[[:space:]]\+/ /g' || true)
  nreg=$(compgen -G "fuzz/regressions/$t/*" | wc -l || true)
  corpus=$(ls "$BUILD_DIR/fuzz-work/$t" | wc -l)
  status=ok
  if [ "$rc" -ne 0 ]; then
    why=$(cat "$log" "$logs/$t.regressions.log" 2>/dev/null | grep -m1 -oE 'SUMMARY: [^(]*' || true)
    status="FAILED (exit $rc: ${why#SUMMARY: })"
    failed=1
  fi
  per_s=$([ -n "$secs" ] && [ "$secs" -gt 0 ] && echo $(( ${execs:-0} / secs )) || echo "-")
  printf 'sanitize: %-22s %s: %s executions in %ss (%s/s), corpus %s, regressions %s\n' \
    "$t" "$status" "${execs:-0}" "${secs:-?}" "$per_s" "$corpus" "$nreg"
  rows_fuzz+="| $t | ${execs:-0} | ${secs:-?} | $per_s | $corpus | $nreg | $status | \`${final:-}\` |"$'\n'
done
t_end=$(date +%s)

report="$BUILD_DIR/fuzz_report.md"
{
  echo "# Sanitizer and fuzzing report"
  echo
  echo "$(date -u '+%Y-%m-%d %H:%M UTC'), $(uname -n), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)," \
       "$(clang++ --version | head -1), commit $(git rev-parse --short HEAD 2>/dev/null || echo '?')"
  echo
  echo "Wall time: $((t_end - t0)) s (configure + build $((t_built - t0)) s, tests $((t_tests - t_built)) s," \
       "fuzzing $((t_fuzz - t_tests)) s: $FUZZ_SECONDS s a target, $FUZZ_PARALLEL at a time; suites $TEST_PARALLEL at a time)."
  echo
  echo "## Test suites under ASan + UBSan (LeakSanitizer on)"
  echo
  echo "| suite | passed | failed | skipped | sanitizer reports | s | status |"
  echo "| --- | ---: | ---: | ---: | ---: | ---: | --- |"
  printf '%s' "$rows_tests"
  echo
  echo "## Fuzz targets (libFuzzer, -max_total_time=$FUZZ_SECONDS -timeout=10 -rss_limit_mb=2048)"
  echo
  echo "| target | executions | s | exec/s | corpus after | regression inputs | status | final stats |"
  echo "| --- | ---: | ---: | ---: | ---: | ---: | --- | --- |"
  printf '%s' "$rows_fuzz"
} > "$report"
echo "sanitize: wall time $((t_end - t0)) s; report $report"
if [ "$failed" -ne 0 ]; then
  echo "sanitize: FAILED (logs in $logs, failing fuzz inputs in $BUILD_DIR/fuzz-artifacts)"
  exit 1
fi
echo "sanitize: ok"
