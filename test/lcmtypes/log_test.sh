#!/usr/bin/env bash
# lcm-logger records C++ publishers of every type; Java decodes the log with the project's jar
# and re-encodes every event to the same bytes.
#   log_test.sh CLASSPATH PUBLISHER TYPES EXPECTED_CHANNELS [--key]
# --key: the publisher authenticates its command channels (docs/SECURITY.md): the trailer after
# the LCM bytes must not disturb the decoding.
set -euo pipefail
[[ "${DBHG_NETNS:-}" == 1 ]] || { echo "log_test.sh: run me through tools/netns-run" >&2; exit 2; }
classpath=$1 publisher=$2 types=$3 channels=$4 key=${5:-}
url="udpm://239.255.76.67:7667?ttl=0"
work=$(mktemp -d)
logger=""
cleanup() { [[ -n "$logger" ]] && kill "$logger" 2>/dev/null || true; wait 2>/dev/null || true; rm -rf "$work"; }
trap cleanup EXIT
key_args=() min_authenticated=()
if [[ $key == --key ]]; then
  printf 'key 5 %s\n' "$(od -An -tx1 -N32 /dev/urandom | tr -d ' \n')" >"$work/key"
  chmod 600 "$work/key"
  key_args=(--key "$work/key") min_authenticated=(8)  # 4 channels, 2 rounds
fi

lcm-logger --lcm-url="$url" --force "$work/samples.lcmlog" >"$work/logger.log" 2>&1 &
logger=$!
sleep 0.5
"$publisher" --lcm-url "$url" "${key_args[@]}" --rounds 2 --interval-ms 200
sleep 0.5
kill -INT "$logger"
wait "$logger" || true
logger=""
java -cp "$classpath" dbhg.check.LogCheck "$work/samples.lcmlog" "$channels" "$types" \
  "${min_authenticated[@]}"
