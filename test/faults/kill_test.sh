#!/usr/bin/env bash
# Kill -9 and restart during a lockstep collection mission (docs/RELIABILITY.md): the sequencer
# killed during the first Deliver (the new one takes up where it stood from its --journal: no OP
# lost and resent, no OP dispatched twice), the deliberator during the first Deliver (it resumes
# from its state file), the controller during the second Find/Get. Each mission must finish the
# OP the kill interrupted (the first Deliver, then its Drop: one target delivered; the second
# Find/Get) without failing it, and the logs must show the recovery: the journal taken up, or
# `resume` and no target sent again. Whether the whole mission then succeeds is a figure, not a
# test: a restarted controller rejoins the lockstep at a frame that depends on the machine's
# load, so the rest of the mission differs run to run; tools/fault-trials reports the completion
# rate over 20 seeds (docs/RELIABILITY.md). Kill times are sim times (run_trial.sh --kill); the
# assertions are on events, not wall time.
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
# The restarted sequencer took up the killed one's frames from its journal (run_trial.sh gives
# --journal with --kill) ...
grep -q 'dbhg_sequencer: --journal .*: took up frames 1 to [1-9]' "$work/sequencer/sequencer.log" ||
  { echo "kill_test: sequencer: the restarted sequencer did not take up its journal"; exit 1; }
# ... so the deliberator never saw its OP gone (no resend as lost) ...
! grep -q 'event=lost' "$work/sequencer/deliberator.log" ||
  { echo "kill_test: sequencer: the deliberator saw the OP lost"
    grep 'event=lost' "$work/sequencer/deliberator.log"; exit 1; }
# ... and no OP was dispatched twice, under any id, by the two processes together (their log
# lines are in one file): the interrupted Deliver's hierarchy ran on, it was not sent again.
python3 - "$work/sequencer/sequencer.log" <<'PY' || exit 1
import json, sys
ops = []
for line in open(sys.argv[1]):
    if line.startswith("{"):
        e = json.loads(line)
        if e["event"] == "dispatch":
            ops.append(e["op_id"])
if not ops or len(ops) != len(set(ops)):
    print("kill_test: sequencer: OPs dispatched more than once:", ops)
    sys.exit(1)
PY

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
