#!/usr/bin/env bash
# Replay (docs/CONTRACTS.md, "Replay"): a recorded lockstep trial replays into a fresh sequencer
# and a fresh controller with every output reproduced; a replay under another configuration
# names the first divergence and exits 1; a real-time trial recorded by lcm-logger replays too,
# reporting how many outputs it reproduced. Run through tools/netns-run by ctest.
#   replay_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
exe() { find "$build" -type f -name "$1" -perm -u+x | head -n 1; }
sequencer=$(exe dbhg_sequencer) controller=$(exe ubf_controller)
work=$(mktemp -d)
logger=""
cleanup() { [[ -n "$logger" ]] && kill -INT "$logger" 2>/dev/null; wait 2>/dev/null || true; rm -rf "$work"; }
trap cleanup EXIT
fail() { echo "replay_test: $*"; exit 1; }
lib="$src/behaviors/lib.yaml"

# Lockstep: the collection's first target, laser and sonar in play (predictive), 90 s.
build_dir=$build bash "$src/tools/lib/run_trial.sh" --out "$work/lock" --quiet \
  --world "$src/sim_ode/worlds/power.yaml" --plan "$src/tools/plans/collect.yaml" \
  --strategy predictive --seed 4 --until-sim-s 90 >"$work/lock.log" 2>&1 ||
  { cat "$work/lock.log"; fail "the lockstep trial failed"; }
log="$work/lock/bus.lcmlog"
out=$("$sequencer" --behaviors "$lib" --replay "$log") || fail "sequencer replay: $out"
echo "sequencer: $out"
[[ "$out" =~ ^[1-9][0-9]*\ outputs\ reproduced ]] || fail "sequencer replay printed: $out"
out=$("$controller" --replay "$log") || fail "controller replay: $out"
echo "controller: $out"
[[ "$out" =~ ^[1-9][0-9]*\ outputs\ reproduced ]] || fail "controller replay printed: $out"

# Every hierarchy in UBF_CHUNKs: both replays reproduce the run, the chunks included.
build_dir=$build bash "$src/tools/lib/run_trial.sh" --out "$work/chunked" --quiet \
  --world "$src/sim_ode/worlds/power.yaml" --plan "$src/tools/plans/collect.yaml" \
  --strategy predictive --seed 4 --until-sim-s 40 \
  --sequencer-arg --chunk-above --sequencer-arg 200 >"$work/chunked.log" 2>&1 ||
  { cat "$work/chunked.log"; fail "the chunked lockstep trial failed"; }
clog="$work/chunked/bus.lcmlog"
[[ $(grep -a -c UBF_CHUNK "$clog") -gt 0 ]] || fail "the chunked trial sent no UBF_CHUNK"
out=$("$sequencer" --behaviors "$lib" --replay "$clog" --chunk-above 200) ||
  fail "sequencer replay, chunked: $out"
echo "sequencer, chunked: $out"
[[ "$out" =~ ^[1-9][0-9]*\ outputs\ reproduced ]] || fail "sequencer replay printed: $out"
out=$("$controller" --replay "$clog") || fail "controller replay, chunked: $out"
echo "controller, chunked: $out"
[[ "$out" =~ ^[1-9][0-9]*\ outputs\ reproduced ]] || fail "controller replay printed: $out"
rc=0
out=$("$sequencer" --behaviors "$lib" --replay "$clog") || rc=$?
echo "sequencer, chunked log replayed without --chunk-above: $out"
[[ $rc == 1 ]] || fail "a sequencer replay that sends the hierarchies whole should diverge"

# Another configuration diverges, and the replay says where.
rc=0
out=$("$sequencer" --behaviors "$lib" --replay "$log" --resend-ms 100) || rc=$?
echo "sequencer, --resend-ms 100: $out"
[[ $rc == 1 && "$out" == *"first divergence: UBF_HIERARCHY at frame "*": ubf_hierarchy_t."* ]] ||
  fail "a sequencer replay with another resend period should diverge on UBF_HIERARCHY (exit $rc)"
rc=0
out=$("$controller" --replay "$log" --no-laser-odometry) || rc=$?
echo "controller, --no-laser-odometry: $out"
# The pose estimate or the scan count, whichever the status carries first (with perception after
# the command both differ from frame 2 on).
first_status='first divergence: UBF_STATUS at frame [0-9]+.*\.(pose_[a-z_]+|scan_matches): recorded'
[[ $rc == 1 && "$out" =~ $first_status ]] ||
  fail "a controller replay without laser odometry should diverge on the pose or scan_matches" \
    "(exit $rc)"

# Real time, recorded with lcm-logger: replays, reporting what it reproduced.
lcm-logger --lcm-url="udpm://239.255.76.67:7667?ttl=0" --force "$work/rt.lcmlog" >/dev/null 2>&1 &
logger=$!
sleep 0.5
build_dir=$build bash "$src/tools/lib/run_trial.sh" --out "$work/rt" --quiet --realtime \
  --world "$src/sim_ode/worlds/power.yaml" --plan "$src/tools/plans/collect.yaml" \
  --strategy none --seed 4 --until-sim-s 8 --timeout-s 60 >"$work/rt.log" 2>&1 ||
  { cat "$work/rt.log"; fail "the real-time trial failed"; }
kill -INT "$logger"; wait "$logger" 2>/dev/null || true
logger=""
for who in sequencer controller; do
  rc=0
  if [[ $who == sequencer ]]; then
    out=$("$sequencer" --behaviors "$lib" --replay "$work/rt.lcmlog") || rc=$?
  else
    out=$("$controller" --replay "$work/rt.lcmlog") || rc=$?
  fi
  echo "$who, real time: $out"
  [[ $rc == 0 || $rc == 1 ]] || fail "$who: a real-time replay exited $rc"
  [[ "$out" =~ ([0-9]+)\ (outputs\ reproduced|reproduced) ]] || fail "$who: no count in: $out"
  [[ "$out" =~ ^0\ outputs || "$out" == *" 0 reproduced"* ]] && fail "$who: nothing reproduced"
done
echo "replay_test: ok"
