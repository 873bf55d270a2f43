#!/usr/bin/env bash
# The plugins as a person uses them: the whole stack in real time inside the private namespace,
# the real lcm-spy under Xvfb with the plugins on its classpath, both views opened through
# lcm-spy's menu action, what they drew compared with the bus, a screenshot to PNG.
#   spy_live_test.sh CLASSPATH BUILD_DIR OUT_DIR
set -euo pipefail
[[ "${DBHG_NETNS:-}" == 1 ]] ||
  { echo "spy_live_test.sh: run me through tools/netns-run" >&2; exit 2; }
[[ $# -eq 3 ]] || { echo "usage: spy_live_test.sh CLASSPATH BUILD_DIR OUT_DIR" >&2; exit 2; }
classpath=$1 build_dir=$2 out=$3
root=$(cd "$(dirname "$0")/../.." && pwd)
fixtures="$root/test/fixtures/integration"
url="udpm://239.255.76.67:7667?ttl=0"
rm -rf "$out"
mkdir -p "$out"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
}
trap cleanup EXIT

source "$root/tools/lib/common.sh"
dbhg_xvfb "$out/xvfb.log" 1600x1000x24
pids+=("$DBHG_XVFB_PID")

# lcm-spy first, so the plugins see every UBF_HIERARCHY the sequencer sends.
java -Djava.net.preferIPv4Stack=true -Xmx384m -Ddbhg.lcm.url="$url" -cp "$classpath" \
  dbhg.spy.LiveSpyCheck "$url" "$out" "$out/ready" 150 >"$out/check.log" 2>&1 &
check=$!
pids+=($check)
for _ in $(seq 300); do
  [[ -e "$out/ready" ]] && break
  kill -0 "$check" 2>/dev/null || break
  sleep 0.1
done
[[ -e "$out/ready" ]] || { echo "lcm-spy did not start"; cat "$out/check.log"; exit 1; }

# One collection cycle in real time: Find/Get, then the swap to Deliver at about 15 s (the
# margins are for a loaded machine; the check ends the run once it has seen the swap).
build_dir="$build_dir" bash "$root/tools/lib/run_trial.sh" --out "$out/run" --realtime --quiet \
  --world "$fixtures/one_target.yaml" --plan "$fixtures/collect_one.yaml" --strategy none \
  --seed 1 --until-sim-s 120 --timeout-s 140 >"$out/run.log" 2>&1 &
trial=$!
pids+=($trial)

status=0
wait "$check" || status=$?
cat "$out/check.log"
if [[ $status -ne 0 ]]; then
  echo "--- last lines of the stack's logs ($out/run)"
  for f in "$out"/run/*.log; do [[ -f "$f" ]] && { echo "== $f"; tail -n 5 "$f"; }; done
fi
exit "$status"
