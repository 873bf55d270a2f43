# One run of the whole stack: dbhg_launch (tools/launch/launch_main.cc; --help lists its
# options), which holds the one start order of the stack and its bus handshake, and makes the
# private network and PID namespace itself when it is not inside one already.
#   run_trial.sh --out DIR --world WORLD.yaml --plan PLAN.yaml --strategy S --seed N
#                [--behaviors LIB.yaml]... [--realtime] [--until-delivered N] [--until-op NAME]
#                [--until-sim-s T] [--timeout-s S] [--sim-arg ARG]... [--two-hosts] [--bridge]
#                [--quiet] [--kill NAME@T] [--controller-arg ARG]... [--sequencer-arg ARG]...
#                [--key FILE] [--robot NAME] [--rt-priority N] [--bus-logs]
# The executables are those of ${build_dir:-DBHG_ROOT/build}.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
build_dir=${build_dir:-$DBHG_ROOT/build}
launch="$build_dir/tools/launch/dbhg_launch"
if [[ ! -x "$launch" ]]; then
  echo "run_trial.sh: $launch is not built (cmake --build $build_dir --target dbhg_launch)" >&2
  exit 2
fi
exec "$launch" --build-dir "$build_dir" "$@"
