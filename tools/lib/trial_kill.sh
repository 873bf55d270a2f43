# Sourced by run_trial.sh for --kill NAME@T (lockstep, one host): kill_and_restart waits for the
# sim clock to reach T (dbhg_sim_time_wait listens to P2AT_FRAME), kills NAME with SIGKILL and
# starts it again with run_trial.sh's start_NAME, its log appended. The simulator stalls on the
# killed participant (naming it on stderr every 3 s) until the new one answers the republished
# frame. The frame of the kill depends on wall timing: the waiter returns on the first frame at
# or after T, and the kill lands some frames later. DIR/kill.log says what was done: the frame
# seen at T and the frame the simulator stalled on (heard republished after the kill).
kill_and_restart() {
  local name=${1%@*} at=${1#*@}
  case "$name" in
    controller|sequencer|deliberator) ;;
    *) echo "run_trial.sh: --kill: unknown process '$name' (controller, sequencer, deliberator)" >&2
       return 2 ;;
  esac
  local seen
  seen=$("$(exe dbhg_sim_time_wait)" --lcm-url "$url" "${robot[@]}" --at-s "$at" --wall-timeout-s "$timeout_s") ||
    { echo "event=not_killed why=\"no frame at $at s\"" >>"$out/kill.log"; return 0; }
  local pid
  pid=$(cat "$out/$name.pid")
  [[ $name == deliberator ]] && : >"$out/restarting"
  kill -KILL "$pid" 2>/dev/null || true
  local i  # gone, or a zombie its parent (run_trial.sh) has not reaped yet
  for i in $(seq 200); do
    [[ -e /proc/$pid && $(awk '{print $3}' "/proc/$pid/stat" 2>/dev/null) != Z ]] || break
    sleep 0.01
  done
  # Dead for a moment: the simulator stalls on the frame the killed process did not answer and
  # republishes it every 200 ms; the first frame heard now is that one.
  sleep 0.3
  local stalled
  stalled=$("$(exe dbhg_sim_time_wait)" --lcm-url "$url" "${robot[@]}" --at-s 0 --wall-timeout-s 5) || stalled="frame=-1 t_s=-1"
  echo "event=killed process=$name pid=$pid at_s=$at seen_${seen// / seen_} stalled_${stalled// / stalled_}" >>"$out/kill.log"
  "start_$name"
  local new=$!
  echo "$new" >"$out/$name.pid"
  echo "$new" >>"$out/restarted.pids"
  rm -f "$out/restarting"
  echo "event=restarted process=$name pid=$new" >>"$out/kill.log"
}
