#!/usr/bin/env bash
# Kill -9 and restart during a lockstep collection mission (docs/RELIABILITY.md): the sequencer
# killed during the first Deliver (the OP is resent to the new one with its op_id), the
# deliberator during the first Deliver (it resumes from its state file), the controller during
# the second Find/Get. Each mission must deliver both targets, and the deliberator's log must
# show the recovery: `lost` then `ack` of the same op_id, or `resume` and no target sent again.
# Kill times are sim times (run_trial.sh --kill); the assertions are on events, not wall time.
# Run through tools/netns-run by ctest.
#   kill_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
work=$(mktemp -d)
ok=0
trap '[[ $ok == 1 ]] && rm -rf "$work" || echo "kill_test: the runs are kept in $work"' EXIT

trial() {  # trial NAME KILL
  local out=$work/$1
  mkdir -p "$out"
  build_dir=$build bash "$src/tools/lib/run_trial.sh" --out "$out" --quiet --seed 1 \
    --world "$src/sim_ode/worlds/power.yaml" --plan "$src/tools/plans/collect.yaml" \
    --strategy lenient --sim-arg --battery-capacity-wh --sim-arg 259.2 \
    --until-delivered 2 --until-sim-s 400 --timeout-s 200 --kill "$2" >"$out.log" 2>&1 ||
    { echo "kill_test: $1: run_trial.sh failed"; cat "$out.log"; exit 1; }
  grep -q '^event=killed process=' "$out/kill.log" || { echo "kill_test: $1: nothing was killed"; exit 1; }
  grep -q '^event=restarted process=' "$out/kill.log" || { echo "kill_test: $1: no restart"; exit 1; }
  grep -q '"delivered": 2,' "$out/summary.json" ||
    { echo "kill_test: $1: the mission did not deliver both targets"; cat "$out/summary.json"; exit 1; }
  grep -q 'event=mission_complete' "$out/deliberator.log" ||
    { echo "kill_test: $1: the deliberator did not report the mission complete"; exit 1; }
  echo "kill_test: $1: $(cat "$out/kill.log" | tr '\n' ' ')"
}

# The first Deliver of seed 1 runs from about 26 s to 61 s of sim time.
trial sequencer sequencer@40
lost=$(grep -o 'event=lost op_id=[0-9]*' "$work/sequencer/deliberator.log" | head -n 1 | cut -d= -f3)
[[ -n "$lost" ]] || { echo "kill_test: sequencer: the deliberator never resent the lost OP"; exit 1; }
awk -v id="$lost" '/event=lost/ {l=1} l && $0 ~ "event=ack op_id=" id " " {found=1} END {exit !found}' \
  "$work/sequencer/deliberator.log" ||
  { echo "kill_test: sequencer: the restarted sequencer never acknowledged OP $lost"; exit 1; }
! grep -q 'event=failed' "$work/sequencer/deliberator.log" ||
  { echo "kill_test: sequencer: an OP failed"; grep 'event=failed' "$work/sequencer/deliberator.log"; exit 1; }

trial deliberator deliberator@40
grep -q 'event=resume .*op=Deliver target=first' "$work/deliberator/deliberator.log" ||
  { echo "kill_test: deliberator: it did not resume the first Deliver"; exit 1; }
# Resumed in the first Deliver: it goes on with the first target's Drop, and never sends the
# first target's Find/Get or Deliver again.
! sed -n '/event=resume/,$p' "$work/deliberator/deliberator.log" |
  grep -Eq 'event=send .*op=(Find/Get|Deliver) target=first' ||
  { echo "kill_test: deliberator: the restarted deliberator sent the first target again"; exit 1; }

trial controller controller@90
! grep -q 'event=failed' "$work/controller/deliberator.log" ||
  { echo "kill_test: controller: an OP failed"; exit 1; }
ok=1
echo "kill_test: ok"
