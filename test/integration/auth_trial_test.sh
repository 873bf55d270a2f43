#!/usr/bin/env bash
# Authenticated lockstep trials (docs/SECURITY.md): every program refuses a key file that group
# or others may read (exit 2, the file and its mode named); a trial with --key delivers its
# target with every command accepted and none refused, twice with the same messages on every
# channel (the counters run from the run, not the clock); and a run whose deliberator signs with
# another key gets none of its OPs through: the sequencer counts them refused. Run through
# tools/netns-run by ctest.
#   auth_trial_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
exe() { find "$build" -type f -name "$1" -perm -u+x | head -n 1; }
compare=$(exe dbhg_lcmlog_compare)
[[ -n "$compare" ]] || { echo "auth_trial_test: dbhg_lcmlog_compare is not built" >&2; exit 2; }
work=$(mktemp -d)
ok=0
cleanup() {
  if [[ $ok == 1 ]]; then rm -rf "$work"; else echo "auth_trial_test: kept in $work"; fi
}
trap cleanup EXIT
fail() { echo "auth_trial_test: $*"; exit 1; }

secret() { od -An -tx1 -N32 /dev/urandom | tr -d ' \n'; }
printf '# test key\nkey 17 %s\n' "$(secret)" >"$work/key"
chmod 600 "$work/key"
printf 'key 99 %s\n' "$(secret)" >"$work/other"
chmod 600 "$work/other"
cp "$work/key" "$work/open"
chmod 644 "$work/open"

world=$src/test/fixtures/integration/one_target.yaml
plan=$src/test/fixtures/integration/collect_one.yaml
refuses() {  # refuses NAME ARGS...: exit 2 naming the key file and its mode
  local name=$1 rc=0 err
  shift
  err=$(timeout 20 "$(exe "$name")" "$@" --key "$work/open" 2>&1 >/dev/null) || rc=$?
  [[ $rc == 2 && "$err" == *"$work/open: mode 0644"*"must be 0600"* ]] ||
    fail "$name with a 0644 key: exit $rc, '$err'"
}
refuses ubf_controller --lockstep
refuses p2at_sim --world "$world"
refuses dbhg_sequencer --behaviors "$src/behaviors/lib.yaml"
refuses dbhg_deliberator --plan "$plan" --strategy none
refuses p2at_bridge --port /dev/null

trial() {  # trial OUT ARGS...
  local out=$1
  shift
  build_dir=$build bash "$src/tools/lib/run_trial.sh" --out "$out" --quiet --world "$world" \
    --plan "$plan" --strategy none --seed 3 "$@" >"$out.log" 2>&1 ||
    { cat "$out.log"; tail -n 5 "$out"/*.log; fail "run_trial.sh $* failed"; }
}
authenticated() {  # authenticated LOG CHANNEL: accepted some, refused none
  grep -Eq "auth $2: accepted [1-9][0-9]*, rejected 0 " "$1" ||
    { cat "$1"; fail "$1: $2 not all accepted"; }
}
for run in a b; do
  trial "$work/$run" --key "$work/key" --until-delivered 1 --until-sim-s 200 --timeout-s 90
  python3 -c 'import json, sys; sys.exit(json.load(open(sys.argv[1]))["ended_by"] != "delivered")' \
    "$work/$run/summary.json" ||
    { cat "$work/$run/summary.json"; fail "run $run: the target was not delivered"; }
  authenticated "$work/$run/controller.log" UBF_HIERARCHY
  authenticated "$work/$run/sequencer.log" DBHG_OP
  authenticated "$work/$run/sim.log" P2AT_CMD
  authenticated "$work/$run/sim.log" P2AT_DEVICE_CMD
done
"$compare" "$work/a/bus.lcmlog" "$work/b/bus.lcmlog" ||
  fail "two authenticated runs of one seed sent different messages"

# The deliberator alone holds another key: its OPs never reach the executive.
mkdir -p "$work/foreign"
timeout 60 "$(exe dbhg_sequencer)" --behaviors "$src/behaviors/lib.yaml" --key "$work/key" \
  >"$work/foreign/sequencer.log" 2>&1 &
sequencer=$!
# Ready when it says so (its subscriptions exist by then), not after a guessed delay.
for _ in $(seq 300); do
  grep -q ' behaviors, on ' "$work/foreign/sequencer.log" && break
  kill -0 "$sequencer" 2>/dev/null || { cat "$work/foreign/sequencer.log"; fail "sequencer died"; }
  sleep 0.1
done
timeout 30 "$(exe dbhg_deliberator)" --plan "$plan" --strategy none --op-id-base 1 \
  --key "$work/other" --max-wall-s 3 >"$work/foreign/deliberator.log" 2>&1 || true
kill -TERM "$sequencer"
wait "$sequencer" || true
grep -Eq "auth DBHG_OP: accepted 0, rejected [1-9][0-9]* \(unauthenticated 0, wrong key id [1-9]" \
  "$work/foreign/sequencer.log" || { cat "$work/foreign/sequencer.log"; fail "foreign OPs"; }
echo "auth_trial_test: 0644 keys refused by 5 programs; 2 authenticated lockstep runs" \
  "delivered, the same bus bytes; foreign-key OPs refused"
ok=1
