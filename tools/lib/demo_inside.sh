# The demo's body, inside the private network namespace (started by tools/demo).
set -euo pipefail
source "$DBHG_ROOT/tools/lib/common.sh"
url="udpm://239.255.76.67:7667?ttl=0"
work=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; rm -rf "$work"; }
trap cleanup EXIT

# 1. The bus: one message on every channel, recorded by lcm-logger and decoded in Java with the
#    project's types jar, the same classes lcm-spy uses.
dbhg_log "bus check: every channel's type over LCM in this namespace"
publisher=$(find "$build_dir" -type f -name dbhg_publish_samples -perm -u+x | head -n 1)
checks_jar=$(find "$build_dir" -name dbhg_checks.jar | head -n 1)
types_jar="$build_dir/lcmtypes/dbhg_lcmtypes.jar"
types=$(sed -n '/^set(DBHG_LCM_TYPES/,/)/p' "$DBHG_ROOT/lcmtypes/CMakeLists.txt" | tr -s ' \n' ' ' |
        sed 's/set(DBHG_LCM_TYPES//; s/).*//' | xargs | tr ' ' ',')
lcm-logger --lcm-url="$url" --force "$work/bus.lcmlog" >/dev/null 2>&1 &
logger=$!
pids+=($logger)
sleep 0.5
"$publisher" --lcm-url "$url" --rounds 1 >/dev/null
sleep 0.3
kill -INT "$logger"; wait "$logger" 2>/dev/null || true
java -cp "/usr/share/java/lcm.jar:$types_jar:$checks_jar" dbhg.check.LogCheck "$work/bus.lcmlog" 16 "$types"

if [[ "$spy" == 1 && -z "${DISPLAY:-}" ]]; then
  echo "--spy: no DISPLAY, so lcm-spy cannot open a window here; run it where X is available" >&2
elif [[ "$spy" == 1 ]]; then
  dbhg_log "opening lcm-spy on the namespace's bus (UBF_STATUS and DBHG_STATUS open the plugins)"
  "$DBHG_ROOT/tools/lcm-spy" --build-dir "$build_dir" --lcm-url="$url" >"$work/spy.log" 2>&1 &
  pids+=($!)
  # The sequencer sends a hierarchy only until the controller echoes it: start the run once the
  # plugins listen (lcm-spy prints "Found N plugins" when its start-up is done).
  for _ in $(seq 200); do grep -q '^Found [0-9]* plugins' "$work/spy.log" && break; sleep 0.1; done
fi

if [[ -z "$DBHG_EXE_SIM" || -z "$DBHG_EXE_CONTROLLER" || -z "$DBHG_EXE_SEQUENCER" || -z "$DBHG_EXE_DELIBERATOR" ]]; then
  echo
  echo "The end-to-end $scenario scenario needs p2at_sim, ubf_controller, dbhg_sequencer and"
  echo "dbhg_deliberator; not all of them are built (see the list above), so it does not run."
  exit 1
fi

results="$DBHG_ROOT/results/demo"
rm -rf "$results"
mkdir -p "$results"
trial=(bash "$DBHG_ROOT/tools/lib/run_trial.sh" --seed 1)
[[ "$realtime" == 1 ]] && trial+=(--realtime)
mode=$([[ "$realtime" == 1 ]] && echo "real time" || echo "lockstep")
report="/usr/bin/python3 $DBHG_ROOT/tools/lib/demo_report.py"
clock=()
[[ "$realtime" == 1 ]] && clock=(--wall)  # real time: the stamps are the wall clock's

if [[ "$scenario" == power ]]; then
  dbhg_log "power scenario (paper Fig. 4): find two yellow targets, deliver them to (5.5, -5.5); strategy $strategy, $mode"
  "${trial[@]}" --out "$results/power" --world "$DBHG_ROOT/sim_ode/worlds/power.yaml" \
    --plan "$DBHG_ROOT/tools/plans/collect.yaml" --strategy "$strategy" \
    --until-delivered 2 --until-sim-s 400 --timeout-s "$([[ "$realtime" == 1 ]] && echo 450 || echo 300)" |
    $report progress "${clock[@]}"
  dbhg_log "result ($results/power)"
  $report table "$results/power"
else
  dbhg_log "hallway scenario (paper Fig. 3): (0, 0) to (5, 4), without and with the VFH add-on library; $mode"
  for variant in baseline vfh; do
    libs=(--behaviors "$DBHG_ROOT/behaviors/lib.yaml")
    [[ "$variant" == vfh ]] && libs+=(--behaviors "$DBHG_ROOT/behaviors/vfh.yaml")
    dbhg_log "library: ${libs[*]}"
    "${trial[@]}" --out "$results/$variant" --world "$DBHG_ROOT/sim_ode/worlds/hallway.yaml" \
      --plan "$DBHG_ROOT/tools/plans/hallway.yaml" --strategy none "${libs[@]}" \
      --until-op Traverse --until-sim-s 90 --timeout-s "$([[ "$realtime" == 1 ]] && echo 120 || echo 60)" |
      $report progress "${clock[@]}"
  done
  dbhg_log "result ($results)"
  $report compare "$results" baseline vfh
fi
