#!/usr/bin/env bash
# lcm-spy, headless under Xvfb, inside the private namespace: while every channel's type is
# published once per round, lcm-spy must find every project type and decode every message.
#   spy_test.sh CLASSPATH PUBLISHER TYPES EXPECTED_CHANNELS [--key|""] [ROBOTS]
# --key: the publisher authenticates its command channels (docs/SECURITY.md): the trailer after
# the LCM bytes must not disturb the decoding.
# With ROBOTS (a,b,...): one publisher per robot at once (--robot), a fleet on one bus; lcm-spy
# must decode every channel of every robot (EXPECTED_CHANNELS each).
set -euo pipefail
[[ "${DBHG_NETNS:-}" == 1 ]] || { echo "spy_test.sh: run me through tools/netns-run" >&2; exit 2; }
classpath=$1 publisher=$2 types=$3 channels=$4 key=${5:-} robots=${6:-}
[[ -z "$robots" ]] || channels=$((channels * $(tr ',' '\n' <<<"$robots" | wc -l)))
url="udpm://239.255.76.67:7667?ttl=0"
work=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; rm -rf "$work"; }
trap cleanup EXIT
key_args=() min_authenticated=()
if [[ $key == --key ]]; then
  printf 'key 5 %s\n' "$(od -An -tx1 -N32 /dev/urandom | tr -d ' \n')" >"$work/key"
  chmod 600 "$work/key"
  key_args=(--key "$work/key") min_authenticated=(8)  # 4 channels, 2 rounds
fi

source "$(dirname "$0")/../../tools/lib/common.sh"
dbhg_xvfb "$work/xvfb.log"
pids+=("$DBHG_XVFB_PID")

java -Djava.net.preferIPv4Stack=true -Xmx256m -cp "$classpath" lcm.spy.SpyProbe \
  "$url" "$channels" 20 "$work/ready" "$types" >"$work/probe.log" 2>&1 &
probe=$!
pids+=($probe)
for _ in $(seq 300); do [[ -e "$work/ready" ]] && break; sleep 0.1; done
[[ -e "$work/ready" ]] || { echo "lcm-spy did not start"; cat "$work/probe.log"; exit 1; }

if [[ -z "$robots" ]]; then
  "$publisher" --lcm-url "$url" "${key_args[@]}" --rounds 5 --interval-ms 300
else
  publishers=()
  for r in ${robots//,/ }; do
    "$publisher" --lcm-url "$url" "${key_args[@]}" --robot "$r" --rounds 5 --interval-ms 300 &
    publishers+=($!)
  done
  for p in "${publishers[@]}"; do wait "$p"; done
fi
status=0
wait "$probe" || status=$?
cat "$work/probe.log"
exit "$status"
