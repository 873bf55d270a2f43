#!/usr/bin/env bash
# Determinism of the lockstep stack (docs/CONTRACTS.md, "Determinism"): one short trial per
# configuration run twice, then once more with the CPU saturated by stress-ng; every run must give
# the same messages on every channel (bus.lcmlog, per channel, byte for byte) and byte-identical
# recorder files. Run through tools/netns-run by ctest.
#   determinism_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
compare=$(find "$build" -type f -name dbhg_lcmlog_compare -perm -u+x | head -n 1)
[[ -n "$compare" ]] || { echo "determinism_test: dbhg_lcmlog_compare is not built" >&2; exit 2; }
command -v stress-ng >/dev/null || { echo "determinism_test: stress-ng is missing (tools/test installs it)" >&2; exit 2; }
work=$(mktemp -d)
stress=""
ok=0
cleanup() {
  [[ -n "$stress" ]] && kill "$stress" 2>/dev/null
  wait 2>/dev/null || true
  if [[ $ok == 1 ]]; then rm -rf "$work"; else echo "determinism_test: the runs are kept in $work"; fi
}
trap cleanup EXIT

trial() {  # trial NAME OUT ARGS...
  local name=$1 out=$2
  shift 2
  build_dir=$build bash "$src/tools/lib/run_trial.sh" --out "$out" --quiet "$@" >"$out.log" 2>&1 ||
    { echo "determinism_test: $name: run_trial.sh failed"; cat "$out.log"; tail -n 5 "$out"/*.log; exit 1; }
}

same() {  # same NAME A B
  local name=$1 a=$2 b=$3 f
  "$compare" "$a/bus.lcmlog" "$b/bus.lcmlog" || { echo "determinism_test: $name: the bus traffic differs"; exit 1; }
  for f in trajectory.csv power.csv switches.csv ops.csv summary.json; do
    cmp "$a/$f" "$b/$f" || { echo "determinism_test: $name: $f differs"; exit 1; }
  done
}

check() {  # check NAME ARGS...
  local name=$1
  shift
  mkdir -p "$work/$name"
  trial "$name" "$work/$name/a" "$@"
  trial "$name" "$work/$name/b" "$@"
  same "$name" "$work/$name/a" "$work/$name/b"
  stress-ng --cpu 2 --timeout 300s >/dev/null 2>&1 &
  stress=$!
  trial "$name under stress-ng --cpu 2" "$work/$name/c" "$@"
  kill "$stress" 2>/dev/null; wait "$stress" 2>/dev/null || true
  stress=""
  same "$name under stress-ng --cpu 2" "$work/$name/a" "$work/$name/c"
  echo "determinism_test: $name: 3 runs, the same messages on every channel and the same files"
}

check power_predictive --world "$src/sim_ode/worlds/power.yaml" --plan "$src/tools/plans/collect.yaml" \
  --strategy predictive --seed 7 --until-sim-s 60
check hallway_vfh --world "$src/sim_ode/worlds/hallway.yaml" --plan "$src/tools/plans/hallway.yaml" \
  --behaviors "$src/behaviors/lib.yaml" --behaviors "$src/behaviors/vfh.yaml" --strategy none \
  --seed 2 --until-sim-s 25
# Every hierarchy in UBF_CHUNKs (dbhg_sequencer --chunk-above 200: 2 to 4 chunks each): the chunks
# sent while acting on frame k are all there before k+1, and UBF_STATUS acknowledges as of them.
check power_chunked --world "$src/sim_ode/worlds/power.yaml" --plan "$src/tools/plans/collect.yaml" \
  --strategy predictive --seed 7 --until-sim-s 40 --sequencer-arg --chunk-above --sequencer-arg 200
[[ $(grep -a -c UBF_CHUNK "$work/power_chunked/a/bus.lcmlog") -gt 0 ]] ||
  { echo "determinism_test: power_chunked: no UBF_CHUNK on the bus"; exit 1; }
ok=1
