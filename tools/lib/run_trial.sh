# One run of the whole stack, inside a private network namespace (tools/netns-run bash THIS ...):
# p2at_sim, ubf_controller, dbhg_sequencer, dbhg_recorder and dbhg_deliberator over LCM, until
# the recorder's end condition, the deliberator's exit, or a wall-clock timeout.
#   run_trial.sh --out DIR --world WORLD.yaml --plan PLAN.yaml --strategy S --seed N
#                [--behaviors LIB.yaml]... [--realtime] [--until-delivered N] [--until-op NAME]
#                [--until-sim-s T] [--timeout-s S] [--sim-arg ARG]... [--two-hosts] [--bridge]
#                [--quiet] [--kill NAME@T] [--controller-arg ARG]... [--sequencer-arg ARG]... [--key FILE]
#                [--robot NAME] [--rt-priority N] [--bus-logs]
# --bus-logs (with --two-hosts): lcm-logger on each host records the stamped channels that cross
# the link (DIR/bus_a.lcmlog, DIR/bus_b.lcmlog), so that a stamp that goes back can be traced to
# where it was sent and where it arrived.
# --rt-priority N (real time): the robot's side at SCHED_FIFO priority N, as on the robot's own
# PC: ubf_controller --rt-priority N, and p2at_sim (standing in for the hardware) under chrt.
# --robot NAME: every process takes --robot NAME, its channels NAME/... (a fleet on one bus,
# docs/CONTRACTS.md); several trials with different robots may share one namespace.
# --kill NAME@T (lockstep): kill -9 NAME (controller, sequencer or deliberator) when the sim
# clock reaches T s, then start it again with the same arguments (tools/lib/trial_kill.sh).
# --two-hosts (inside tools/twohost-run): the robot's side (p2at_sim, ubf_controller and the
# recorder) on host B, the sequencer and the deliberator on host A, across the impaired link.
# --bridge (real time only): the simulator speaks P2OS and LMS200 on pseudo-terminals and
# p2at_bridge puts it on the bus (tools/lib/bridge_trial.sh).
# --key FILE: every process authenticates its commands with FILE (docs/SECURITY.md); in lockstep
# the counters run 1, 2, 3, ... per channel, so the run stays byte-for-byte reproducible.
# Logs of every process go to DIR/*.log; the deliberator's progress is echoed unless --quiet.
set -euo pipefail
[[ "${DBHG_NETNS:-}" == 1 ]] || { echo "run_trial.sh: run me through tools/netns-run" >&2; exit 2; }
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

out="" world="" plan="" strategy=none seed=1 realtime=0 quiet=0 timeout_s=300 two_hosts=0 bridge=0
behaviors=() until_args=() sim_args=() controller_args=() sequencer_args=() kill_spec=""
robot=() rt=() key_args=() bus_logs=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) out=$2; shift 2 ;;
    --world) world=$2; shift 2 ;;
    --plan) plan=$2; shift 2 ;;
    --strategy) strategy=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --behaviors) behaviors+=(--behaviors "$2"); shift 2 ;;
    --realtime) realtime=1; shift ;;
    --until-delivered|--until-op|--until-sim-s|--until-ops-done) until_args+=("$1" "$2"); shift 2 ;;
    --timeout-s) timeout_s=$2; shift 2 ;;
    --sim-arg) sim_args+=("$2"); shift 2 ;;
    --controller-arg) controller_args+=("$2"); shift 2 ;;
    --sequencer-arg) sequencer_args+=("$2"); shift 2 ;;
    --robot) robot=(--robot "$2"); shift 2 ;;
    --rt-priority) rt=("$2"); controller_args+=(--rt-priority "$2"); shift 2 ;;
    --kill) kill_spec=$2; shift 2 ;;
    --two-hosts) two_hosts=1; shift ;;
    --quiet) quiet=1; shift ;;
    --bridge) bridge=1; shift ;;
    --key) key_args=(--key "$2"); shift 2 ;;
    --bus-logs) bus_logs=1; shift ;;
    *) echo "run_trial.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ -n "$out" && -n "$world" && -n "$plan" ]] || { echo "run_trial.sh: --out, --world and --plan are required" >&2; exit 2; }
[[ $bridge == 0 || $realtime == 1 ]] || { echo "run_trial.sh: --bridge needs --realtime" >&2; exit 2; }
[[ ${#rt[@]} == 0 || $realtime == 1 ]] || { echo "run_trial.sh: --rt-priority needs --realtime" >&2; exit 2; }
[[ $bus_logs == 0 || $two_hosts == 1 ]] || { echo "run_trial.sh: --bus-logs needs --two-hosts" >&2; exit 2; }
[[ ${#behaviors[@]} -gt 0 ]] || behaviors=(--behaviors "$DBHG_ROOT/behaviors/lib.yaml")
build_dir=${build_dir:-$DBHG_ROOT/build}
exe() {
  local p
  p=$(find "$build_dir" -type f -name "$1" -perm -u+x 2>/dev/null | head -n 1)
  [[ -n "$p" ]] || { echo "run_trial.sh: $1 is not built in $build_dir" >&2; exit 2; }
  echo "$p"
}
mkdir -p "$out"
url="udpm://239.255.76.67:7667?ttl=0"
on_a=() on_b=()  # one machine: every process here
pin_sim=() pin_rest=()
if [[ $realtime == 0 && $two_hosts == 0 ]]; then
  dbhg_cpu_split  # lockstep: the simulator on a CPU of its own (tools/lib/common.sh)
  if [[ -n "$dbhg_sim_cpus" ]]; then
    pin_sim=(taskset -c "$dbhg_sim_cpus")
    pin_rest=(taskset -c "$dbhg_rest_cpus")
  fi
fi
[[ ${#rt[@]} == 0 ]] || pin_sim=(chrt -f "${rt[0]}")  # real time only: nothing pinned
if [[ $two_hosts == 1 ]]; then
  [[ -n "${DBHG_HOST_A:-}" && -n "${DBHG_HOST_B:-}" ]] ||
    { echo "run_trial.sh: --two-hosts runs inside tools/twohost-run" >&2; exit 2; }
  url=$DBHG_TWOHOST_URL
  on_a=(ip netns exec "$DBHG_HOST_A")
  on_b=(ip netns exec "$DBHG_HOST_B")
fi
mode=(--lockstep)
[[ $realtime == 1 ]] && mode=(--realtime)
cmode=(--lockstep)
[[ $realtime == 1 ]] && cmode=()
# Lockstep: every process that decides takes part (docs/CONTRACTS.md); the simulator waits for
# all four at every frame, frame 0 is the roll call (no sleeps needed), and ids derive from the
# seed, so one seed gives the same messages on every channel. The recorder writes them all to
# bus.lcmlog and ends one frame after its condition, or when the deliberator has left.
rmode=(--lockstep --until-left deliberator --bus-log "$out/bus.lcmlog")
qmode=(--lockstep --id-base $((seed * 1000000000 + 1)))
dmode=(--lockstep --op-id-base $((seed * 1000000000 + 1)))
smode=(--lockstep-with controller,sequencer,deliberator,recorder)
if [[ $realtime == 1 ]]; then
  rmode=(--realtime)  # the recorder counts wall-clock stamps from its first message
  qmode=() dmode=() smode=()
fi

pids=()
cleanup() {
  [[ -f "$out/restarted.pids" ]] && pids+=($(cat "$out/restarted.pids"))
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  sleep 0.2
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
}
trap cleanup EXIT

# The controller and the sequencer (and, for --kill, the deliberator) start through functions:
# tools/lib/trial_kill.sh starts a killed one again the same way, its log appended.
start_controller() {  # with --kill, the controller keeps its pose correction in a state file
  local keep=()
  [[ -n "$kill_spec" ]] && "$(exe ubf_controller)" --help | grep -q -- --state-file &&
    keep=(--state-file "$out/controller.state")
  # An odometry jump of more than 0.5 m is a glitch the estimate does not follow (the P2AT
  # makes 0.07 m per message at most; docs/RELIABILITY.md).
  "${on_b[@]}" "${pin_rest[@]}" "$(exe ubf_controller)" --lcm-url "$url" "${cmode[@]}" --max-odometry-step-m 0.5 \
    "${robot[@]}" "${key_args[@]}" "${controller_args[@]}" "${keep[@]}" >>"$out/controller.log" 2>&1 &
}
start_sequencer() {  # with --kill, the sequencer keeps its inputs in a journal to take up again
  local keep=()
  [[ -n "$kill_spec" && ${#key_args[@]} == 0 ]] &&
    "$(exe dbhg_sequencer)" --help | grep -q -- --journal && keep=(--journal "$out/sequencer.journal")
  "${on_a[@]}" "${pin_rest[@]}" "$(exe dbhg_sequencer)" --lcm-url "$url" "${robot[@]}" "${key_args[@]}" "${behaviors[@]}" "${qmode[@]}" \
    "${sequencer_args[@]}" "${keep[@]}" >>"$out/sequencer.log" 2>&1 &
}
start_deliberator() {  # --quiet only; keeps where the mission stands in a state file
  "${on_a[@]}" "${pin_rest[@]}" "$(exe dbhg_deliberator)" --lcm-url "$url" "${robot[@]}" "${key_args[@]}" --plan "$plan" --strategy "$strategy" "${dmode[@]}" \
    --state-file "$out/deliberator.state" --json-summary "$out/deliberator.json" >>"$out/deliberator.log" 2>&1 &
}
if [[ $bus_logs == 1 ]]; then
  stamped='P2AT_POWER|P2AT_FRAME|P2AT_ODOMETRY|P2AT_DEVICE_CMD|UBF_STATUS|UBF_HIERARCHY|DBHG_.*'
  "${on_a[@]}" lcm-logger -f -q --lcm-url="$url" --channel="$stamped" "$out/bus_a.lcmlog" >"$out/logger_a.log" 2>&1 &
  pids+=($!)
  "${on_b[@]}" lcm-logger -f -q --lcm-url="$url" --channel="$stamped" "$out/bus_b.lcmlog" >"$out/logger_b.log" 2>&1 &
  pids+=($!)
fi
: >"$out/controller.log"
: >"$out/sequencer.log"
rm -f "$out/controller.state" "$out/sequencer.journal"
start_controller
pids+=($!)
echo "$!" >"$out/controller.pid"
start_sequencer
pids+=($!)
echo "$!" >"$out/sequencer.pid"
"${on_b[@]}" "${pin_rest[@]}" "$(exe dbhg_recorder)" --lcm-url "$url" "${robot[@]}" --out "$out" --wall-timeout-s "$timeout_s" "${rmode[@]}" "${until_args[@]}" >"$out/recorder.log" 2>&1 &
recorder=$!
echo "$recorder" >"$out/recorder.pid"
pids+=($recorder)
# Real time has no roll call: give the subscribers a moment before the robot and the OPs.
[[ $realtime == 1 ]] && sleep 0.5
if [[ $bridge == 1 ]]; then
  source "$(dirname "${BASH_SOURCE[0]}")/bridge_trial.sh"
  start_sim_and_bridge
else
  "${on_b[@]}" "${pin_sim[@]}" "$(exe p2at_sim)" --lcm-url "$url" "${robot[@]}" "${key_args[@]}" --world "$world" --seed "$seed" "${mode[@]}" "${smode[@]}" "${sim_args[@]}" >"$out/sim.log" 2>&1 &
  pids+=($!)
  echo "$!" >"$out/sim.pid"
fi
[[ $realtime == 1 ]] && sleep 0.3
if [[ -n "$kill_spec" ]]; then
  [[ $quiet == 1 && $realtime == 0 && $two_hosts == 0 ]] ||
    { echo "run_trial.sh: --kill needs --quiet, lockstep and one host" >&2; exit 2; }
  : >"$out/deliberator.log"
  rm -f "$out/deliberator.state"
  start_deliberator
elif [[ $quiet == 1 ]]; then
  "${on_a[@]}" "${pin_rest[@]}" "$(exe dbhg_deliberator)" --lcm-url "$url" "${robot[@]}" "${key_args[@]}" --plan "$plan" --strategy "$strategy" "${dmode[@]}" \
    --json-summary "$out/deliberator.json" >"$out/deliberator.log" 2>&1 &
else
  "${on_a[@]}" "${pin_rest[@]}" "$(exe dbhg_deliberator)" --lcm-url "$url" "${robot[@]}" "${key_args[@]}" --plan "$plan" --strategy "$strategy" "${dmode[@]}" \
    --json-summary "$out/deliberator.json" > >(tee "$out/deliberator.log") 2>&1 &
fi
deliberator=$!
[[ -n "$kill_spec" ]] || echo "$deliberator" >"$out/deliberator.pid"
pids+=($deliberator)
if [[ -n "$kill_spec" ]]; then
  source "$(dirname "${BASH_SOURCE[0]}")/trial_kill.sh"
  echo "$deliberator" >"$out/deliberator.pid"
  kill_and_restart "$kill_spec" &
  killer=$!
  pids+=($killer)
fi

# Wait for the recorder's end condition or the deliberator to finish.
start=$SECONDS
rc=0
while true; do
  if [[ -n "$kill_spec" ]]; then  # the deliberator may have been killed and started again
    [[ -f "$out/restarting" ]] && { sleep 0.05; continue; }
    deliberator=$(cat "$out/deliberator.pid")
    # While the killer has not restarted its process, a deliberator gone is its doing: only the
    # recorder's end (or the timeout) ends the run.
    if kill -0 "$killer" 2>/dev/null && ! grep -q '^event=restarted' "$out/kill.log" 2>/dev/null; then
      if ! kill -0 "$recorder" 2>/dev/null; then wait "$recorder" || rc=$?; break; fi
      if (( SECONDS - start > timeout_s + 5 )); then rc=3; break; fi
      sleep 0.05
      continue
    fi
  fi
  if ! kill -0 "$recorder" 2>/dev/null; then
    wait "$recorder" || rc=$?
    # Ended on the last delivery: the target is in the area while Drop is still finishing (2 to
    # 3 s, which in real time are wall seconds). Let the deliberator see its mission through
    # before the processes are stopped, for at most 5 s.
    if python3 -c 'import json, sys; sys.exit(json.load(open(sys.argv[1]))["ended_by"] != "delivered")' \
        "$out/summary.json" 2>/dev/null; then
      for _ in $(seq 25); do kill -0 "$deliberator" 2>/dev/null || break; sleep 0.2; done
    fi
    break
  fi
  if [[ $realtime == 0 ]] && ! kill -0 "$deliberator" 2>/dev/null; then
    # Lockstep: the recorder ends by itself one frame after the deliberator left; wait for it.
    for _ in $(seq 50); do kill -0 "$recorder" 2>/dev/null || break; sleep 0.1; done
    kill -TERM "$recorder" 2>/dev/null || true
    wait "$recorder" || true
    break
  fi
  if ! kill -0 "$deliberator" 2>/dev/null; then
    sleep 1  # let the last status reach the recorder
    kill -TERM "$recorder" 2>/dev/null || true
    wait "$recorder" || true
    break
  fi
  if (( SECONDS - start > timeout_s + 5 )); then rc=3; break; fi
  sleep 0.2
done
exit $rc
