#!/usr/bin/env bash
# A fleet on one bus (issue 15, line 4; docs/CONTRACTS.md "A fleet on one bus"): two complete
# stacks (simulator, controller, sequencer, deliberator, recorder each), robots `a` and `b`, run
# in lockstep at the same time in one namespace, on one LCM group. Each must complete its mission
# and give exactly what it gives alone: the same messages on every one of its channels
# (bus.lcmlog, byte for byte) and the same recorder files. A recorder without a robot, as lcm-spy
# would, hears both robots' channels and nothing else (LCM's own LCM_SELF_TEST aside). Bad robot names exit 2 in every process.
# Run through tools/netns-run by ctest.
#   fleet_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
exe() { find "$build" -type f -name "$1" -perm -u+x | head -n 1; }
compare=$(exe dbhg_lcmlog_compare)
[[ -n "$compare" ]] || { echo "fleet_test: dbhg_lcmlog_compare is not built" >&2; exit 2; }
work=$(mktemp -d)
ok=0 spy=""
cleanup() {
  [[ -n "$spy" ]] && kill "$spy" 2>/dev/null
  wait 2>/dev/null || true
  if [[ $ok == 1 ]]; then rm -rf "$work"; else echo "fleet_test: the runs are kept in $work"; fi
}
trap cleanup EXIT

# Every process refuses a robot name that would make a channel name longer than 15 characters.
for p in p2at_sim ubf_controller dbhg_sequencer dbhg_deliberator dbhg_recorder p2at_bridge; do
  rc=0
  "$(exe "$p")" --robot robot1 >"$work/bad.log" 2>&1 || rc=$?
  [[ $rc == 2 ]] && grep -q -- "--robot 'robot1': a robot name is at most 4 characters" "$work/bad.log" ||
    { echo "fleet_test: $p --robot robot1 gave exit $rc:"; cat "$work/bad.log"; exit 1; }
done

# Robot a: the hallway with VFH; robot b: the hallway without it (another seed, another path).
args_a=(--robot a --world "$src/sim_ode/worlds/hallway.yaml" --plan "$src/tools/plans/hallway.yaml"
  --behaviors "$src/behaviors/lib.yaml" --behaviors "$src/behaviors/vfh.yaml" --strategy none
  --seed 2 --until-op Traverse --until-sim-s 60)
args_b=(--robot b --world "$src/sim_ode/worlds/hallway.yaml" --plan "$src/tools/plans/hallway.yaml"
  --strategy none --seed 3 --until-op Traverse --until-sim-s 60)
trial() {  # trial OUT ARGS...
  local out=$1
  shift
  build_dir=$build bash "$src/tools/lib/run_trial.sh" --out "$out" --quiet "$@" >"$out.log" 2>&1 ||
    { echo "fleet_test: run_trial.sh $* failed"; cat "$out.log"; tail -n 5 "$out"/*.log; exit 1; }
}
completed() {  # completed OUT: the Traverse OP completed
  python3 -c "import json,sys; s=json.load(open(sys.argv[1]));
sys.exit(0 if any(o['name']=='Traverse' and o['status']=='complete' for o in s['ops']) else 1)" \
    "$1/summary.json" || { echo "fleet_test: $1: Traverse did not complete"; cat "$1/summary.json"; exit 1; }
}
same() {  # same ROBOT A B
  # NAME/ACK carries three participants' acknowledgements: the order in which they answer one
  # frame is the scheduler's (two stacks share the CPUs), so that channel is compared as the set
  # of acknowledgements each participant sent (below), every other one message by message.
  local r=$1
  shift
  "$compare" "$1/bus.lcmlog" "$2/bus.lcmlog" --ignore "$r/ACK" ||
    { echo "fleet_test: $1 and $2: the bus traffic differs"; exit 1; }
  python3 - "$1/bus.lcmlog" "$2/bus.lcmlog" "$r/ACK" <<'PY' || { echo "fleet_test: $1 and $2: $r/ACK differs"; exit 1; }
import struct, sys
def acks(path, channel):
    data, pos, seen = open(path, "rb").read(), 0, set()
    while pos < len(data):
        _, _, _, clen, dlen = struct.unpack_from(">IqqII", data, pos)
        if data[pos + 28:pos + 28 + clen].decode() == channel:
            seen.add(data[pos + 28 + clen:pos + 28 + clen + dlen])
        pos += 28 + clen + dlen
    return seen
a, b = acks(sys.argv[1], sys.argv[3]), acks(sys.argv[2], sys.argv[3])
sys.exit(0 if a == b and a else 1)
PY
  for f in trajectory.csv power.csv switches.csv ops.csv summary.json; do
    cmp "$1/$f" "$2/$f" || { echo "fleet_test: $1 and $2: $f differs"; exit 1; }
  done
}

trial "$work/a_alone" "${args_a[@]}"
trial "$work/b_alone" "${args_b[@]}"
# Both at once, with a robot-less recorder hearing the whole bus as lcm-spy would.
mkdir -p "$work/spy"
"$(exe dbhg_recorder)" --out "$work/spy" --bus-log "$work/spy/bus.lcmlog" --wall-timeout-s 170 \
  >"$work/spy.log" 2>&1 &
spy=$!
sleep 0.3
trial "$work/a_fleet" "${args_a[@]}" &
fleet_a=$!
trial "$work/b_fleet" "${args_b[@]}" &
fleet_b=$!
wait "$fleet_a"
wait "$fleet_b"
kill -TERM "$spy"
wait "$spy" || true
spy=""

for r in a b; do
  completed "$work/${r}_alone"
  completed "$work/${r}_fleet"
  same "$r" "$work/${r}_alone" "$work/${r}_fleet"
done
python3 - "$work" <<'EOF'
import struct, sys
def channels(path):
    data, pos, seen = open(path, "rb").read(), 0, set()
    while pos < len(data):
        _, _, _, clen, dlen = struct.unpack_from(">IqqII", data, pos)
        seen.add(data[pos + 28:pos + 28 + clen].decode())
        pos += 28 + clen + dlen
    return seen
w = sys.argv[1]
a, b, spy = (channels("%s/%s/bus.lcmlog" % (w, d)) for d in ("a_fleet", "b_fleet", "spy"))
spy.discard("LCM_SELF_TEST")  # LCM's own, sent by every process once as it opens the bus
assert all(c.startswith("a/") for c in a) and all(c.startswith("b/") for c in b), (a, b)
assert len(a) >= 14 and len(b) >= 14, (sorted(a), sorted(b))
assert spy == a | b, ("the whole bus", sorted(spy ^ (a | b)))
assert max(len(c) for c in spy) <= 15
print("fleet_test: %d channels of a, %d of b, the whole bus carries exactly them" % (len(a), len(b)))
EOF
echo "fleet_test: both robots completed, each with the same messages and files as alone"
ok=1
