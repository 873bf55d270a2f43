#!/usr/bin/env bash
# Kill -9 and restart during a lockstep collection mission (docs/RELIABILITY.md): the sequencer
# killed during the first Deliver (the OP is resent to the new one with its op_id), the
# deliberator during the first Deliver (it resumes from its state file), the controller during
# the second Find/Get. Each mission must finish the OP the kill interrupted (the first Deliver,
# then its Drop: one target delivered; the second Find/Get) without failing it, and the deliberator's
# log must show the recovery: `lost` then `ack` of the same op_id, or `resume` and no target sent
# again. Whether the whole mission then succeeds is a figure, not a test: the restarted process
# rejoins the lockstep at a frame that depends on the machine's load, so the rest of the mission
# differs run to run; tools/fault-trials reports the completion rate over 20 seeds
# (docs/RELIABILITY.md). Kill times are sim times (run_trial.sh --kill); the assertions are on
# events, not wall time.
# Run through tools/netns-run by ctest.
#   kill_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
work=$(mktemp -d)
ok=0
trap '[[ $ok == 1 ]] && rm -rf "$work" || echo "kill_test: the runs are kept in $work"' EXIT

trial() {  # trial NAME KILL OP#N (the interrupted OP: name and place among its name)
  local out=$work/$1
  mkdir -p "$out"
  build_dir=$build bash "$src/tools/lib/run_trial.sh" --out "$out" --quiet --seed 1 \
    --world "$src/sim_ode/worlds/power.yaml" --plan "$src/tools/plans/collect.yaml" \
    --strategy lenient --sim-arg --battery-capacity-wh --sim-arg 259.2 \
    --until-delivered 2 --until-sim-s 400 --timeout-s 200 --kill "$2" >"$out.log" 2>&1 ||
    { echo "kill_test: $1: run_trial.sh failed"; cat "$out.log"; exit 1; }
  grep -q '^event=killed process=' "$out/kill.log" || { echo "kill_test: $1: nothing was killed"; exit 1; }
  grep -q '^event=restarted process=' "$out/kill.log" || { echo "kill_test: $1: no restart"; exit 1; }
  # The OP the kill interrupted ($3: its name and its 1-based place among the mission's OPs)
  # completed after the restart.
  python3 - "$out/summary.json" "$3" "$1" <<'PY' || exit 1
import json, sys
summary, (name, place), trial = json.load(open(sys.argv[1])), sys.argv[2].split("#"), sys.argv[3]
ops = [op for op in summary["ops"] if op["name"] == name]
if len(ops) < int(place) or ops[int(place) - 1]["status"] != "complete":
    print(f"kill_test: {trial}: {name} #{place} did not complete after the restart")
    print(json.dumps(summary, indent=1))
    sys.exit(1)
PY
  echo "kill_test: $1: $(cat "$out/kill.log" | tr '\n' ' ')"
}

# The first Deliver of seed 1 runs from about 26 s to 61 s of sim time.
trial sequencer sequencer@40 "Deliver#1"
python3 -c 'import json, sys; sys.exit(json.load(open(sys.argv[1]))["delivered"] not in (1, 2))' \
  "$work/sequencer/summary.json" ||
  { echo "kill_test: sequencer: the first target was not delivered"; exit 1; }
lost=$(grep -o 'event=lost op_id=[0-9]*' "$work/sequencer/deliberator.log" | head -n 1 | cut -d= -f3)
[[ -n "$lost" ]] || { echo "kill_test: sequencer: the deliberator never resent the lost OP"; exit 1; }
awk -v id="$lost" '/event=lost/ {l=1} l && $0 ~ "event=ack op_id=" id " " {found=1} END {exit !found}' \
  "$work/sequencer/deliberator.log" ||
  { echo "kill_test: sequencer: the restarted sequencer never acknowledged OP $lost"; exit 1; }
! grep -q "event=failed op_id=$lost " "$work/sequencer/deliberator.log" ||
  { echo "kill_test: sequencer: the lost OP failed"; grep 'event=failed' "$work/sequencer/deliberator.log"; exit 1; }

trial deliberator deliberator@40 "Deliver#1"
python3 -c 'import json, sys; sys.exit(json.load(open(sys.argv[1]))["delivered"] not in (1, 2))' \
  "$work/deliberator/summary.json" ||
  { echo "kill_test: deliberator: the first target was not delivered"; exit 1; }
grep -q 'event=resume .*op=Deliver target=first' "$work/deliberator/deliberator.log" ||
  { echo "kill_test: deliberator: it did not resume the first Deliver"; exit 1; }
# Resumed in the first Deliver: it goes on with the first target's Drop, and never sends the
# first target's Find/Get or Deliver again.
! sed -n '/event=resume/,$p' "$work/deliberator/deliberator.log" |
  grep -Eq 'event=send .*op=(Find/Get|Deliver) target=first' ||
  { echo "kill_test: deliberator: the restarted deliberator sent the first target again"; exit 1; }

trial controller controller@90 "Find/Get#2"
! grep -q 'event=failed .*op=Find/Get target=second' "$work/controller/deliberator.log" ||
  { echo "kill_test: controller: the interrupted Find/Get failed"; exit 1; }
ok=1
echo "kill_test: ok"
