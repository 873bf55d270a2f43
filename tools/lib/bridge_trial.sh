# Sourced by run_trial.sh --bridge: the robot as p2at_sim --serial-pty behind p2at_bridge, so
# that the controller, sequencer and deliberator meet the bridge the real P2AT would have
# (docs/ROBOT.md).
# Uses run_trial.sh's exe, url, world, seed, sim_args, out and pids.

# Starts the simulator on pseudo-terminals and the bridge on them; appends both to pids.
start_sim_and_bridge() {
  "$(exe p2at_sim)" --lcm-url "$url" "${robot[@]}" --world "$world" --seed "$seed" --serial-pty "${sim_args[@]}" \
    >"$out/sim.out" 2>"$out/sim.log" &
  pids+=($!)
  local i
  for i in $(seq 100); do
    grep -q '^lms200: ' "$out/sim.out" 2>/dev/null && break
    sleep 0.05
  done
  local p2os lms
  p2os=$(sed -n 's/^p2os: //p' "$out/sim.out")
  lms=$(sed -n 's/^lms200: //p' "$out/sim.out")
  if [[ -z "$p2os" || -z "$lms" ]]; then
    echo "run_trial.sh: p2at_sim --serial-pty printed no paths" >&2
    exit 1
  fi
  # The bridge's odometry starts at the robot's pose in the world, as an operator would give it.
  local pose
  pose=$(python3 -c 'import math, sys, yaml
s = yaml.safe_load(open(sys.argv[1]))["start"]
print("%g,%g,%g" % (s["x_m"], s["y_m"], math.radians(s["theta_deg"])))' "$world")
  "$(exe p2at_bridge)" --lcm-url "$url" "${robot[@]}" "${key_args[@]}" --port "$p2os" --laser-port "$lms" --start-pose "$pose" \
    >"$out/bridge.log" 2>&1 &
  pids+=($!)
}
