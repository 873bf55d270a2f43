#!/usr/bin/env bash
# Large hierarchies across the impaired link (docs/LINKS.md, "Large hierarchies"): run inside
# tools/twohost-run, a real-time ubf_controller on host B and dbhg_dispatch_probe on host A, which
# dispatches 256-node hierarchies (every leaf gated on 10 conditions) one after the other, each
# resent every 250 ms until UBF_STATUS echoes it, once per MODE (chunked: UBF_CHUNK, the missing
# chunks resent; whole: one UBF_HIERARCHY datagram resent whole). Fails when a dispatch is not echoed within 60 s.
#   tools/twohost-run --loss 0.1 --delay-ms 20 --jitter-ms 5 -- \
#     test/link/chunked_dispatch.sh BUILD_DIR DISPATCHES OUT_DIR MODE...
set -euo pipefail
build=$1 dispatches=$2 out=$3
shift 3
[[ $# -gt 0 ]] ||
  { echo "chunked_dispatch.sh: name at least one mode (chunked, whole)" >&2; exit 2; }
exe() { find "$build" -type f -name "$1" -perm -u+x | head -n 1; }
controller=$(exe ubf_controller) probe=$(exe dbhg_dispatch_probe)
[[ -x "$controller" && -x "$probe" ]] ||
  { echo "chunked_dispatch.sh: build ubf_controller and dbhg_dispatch_probe" >&2; exit 2; }
mkdir -p "$out"
ip netns exec "$DBHG_HOST_B" "$controller" --lcm-url "$DBHG_TWOHOST_URL" \
  >"$out/controller.log" 2>&1 &
ctl=$!
trap 'kill -INT $ctl 2>/dev/null; wait $ctl 2>/dev/null || true' EXIT
sleep 1
rc=0
for mode in "$@"; do
  ip netns exec "$DBHG_HOST_A" "$probe" --lcm-url "$DBHG_TWOHOST_URL" --nodes 256 \
    --gates "${DBHG_PROBE_GATES:-10}" --dispatches "$dispatches" --mode "$mode" --timeout-s 60 \
    --csv "$out/$mode.csv" >"$out/$mode.log" 2>&1 || rc=1
  tail -n 1 "$out/$mode.log"
done
kill -INT $ctl; wait $ctl 2>/dev/null || true
trap - EXIT
grep -h "rejected\|dropped" "$out/controller.log" || true
exit $rc
