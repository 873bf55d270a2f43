# Shared by tools/test, tools/demo, tools/bench, tools/experiment, tools/lcm-spy (sourced).
# Installs the Debian packages the stack needs, configures and builds with CMake.

DBHG_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)

# Everything the build, the tests, the demo and the plots need, by Debian 12 package name.
DBHG_PACKAGES=(
  g++ cmake ninja-build pkg-config
  liblcm-dev liblcm-bin liblcm-java libglib2.0-dev
  libeigen3-dev libode-dev libyaml-cpp-dev catch2 libcli11-dev nlohmann-json3-dev
  openjdk-17-jdk-headless libjchart2d-java xvfb junit4 libhamcrest-java
  iproute2 util-linux procps stress-ng libsodium-dev
  clang-14 libfuzzer-14-dev
  clang-format-14 clang-tidy-14 clang-tools-14
  python3 python3-matplotlib python3-numpy python3-yaml graphviz
  linux-perf
)

# dbhg_xvfb LOG [SCREEN]: starts Xvfb on a display no other X server holds, waits for it, exports
# DISPLAY and sets DBHG_XVFB_PID (the caller stops it). For the headless GUI tests.
dbhg_xvfb() {
  local n
  for _ in $(seq 20); do
    n=$((90 + RANDOM % 400))
    [[ -e "/tmp/.X$n-lock" || -e "/tmp/.X11-unix/X$n" ]] || break
  done
  Xvfb ":$n" -nolisten tcp -screen 0 "${2:-1280x800x24}" >"$1" 2>&1 &
  DBHG_XVFB_PID=$!
  for _ in $(seq 50); do [[ -e "/tmp/.X11-unix/X$n" ]] && break; sleep 0.1; done
  export DISPLAY=":$n"
}

dbhg_log() { printf '\033[1m==> %s\033[0m\n' "$*" >&2; }
dbhg_die() { printf 'error: %s\n' "$*" >&2; exit 1; }

dbhg_missing_packages() {
  local p missing=()
  for p in "${DBHG_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  echo "${missing[@]:-}"
}

# Installs what is missing when root; otherwise names the packages and the command, and stops.
dbhg_ensure_packages() {
  local missing
  missing=$(dbhg_missing_packages)
  [[ -z "$missing" ]] && return 0
  if [[ $(id -u) -ne 0 ]]; then
    printf 'error: missing Debian packages: %s\n' "$missing" >&2
    printf 'install them with:\n  sudo apt-get update && sudo apt-get install -y %s\n' "$missing" >&2
    exit 1
  fi
  dbhg_log "installing missing packages: $missing"
  export DEBIAN_FRONTEND=noninteractive
  # A fresh machine has no package lists yet; refresh them when a package has no candidate.
  local p need_update=0
  for p in $missing; do
    apt-cache policy "$p" 2>/dev/null | grep -q 'Candidate: [^(]' || need_update=1
  done
  if [[ $need_update -eq 1 ]]; then
    apt-get update -qq || dbhg_die "apt-get update failed"
  fi
  # shellcheck disable=SC2086
  if ! apt-get install -y -qq --no-install-recommends $missing >/dev/null; then
    apt-get update -qq && apt-get install -y -qq --no-install-recommends $missing >/dev/null ||
      dbhg_die "apt-get install failed for: $missing"
  fi
}

# dbhg_build BUILD_DIR BUILD_TYPE [cmake -D args...] : configure and build (everything, or the
# targets listed in DBHG_BUILD_TARGETS).
dbhg_build() {
  local dir=$1 type=$2
  shift 2
  local generator=()
  [[ -f "$dir/CMakeCache.txt" ]] || { command -v ninja >/dev/null && generator=(-G Ninja); }
  dbhg_log "configuring $dir ($type)"
  mkdir -p "$dir"
  cmake -S "$DBHG_ROOT" -B "$dir" "${generator[@]}" -DCMAKE_BUILD_TYPE="$type" "$@" >"$dir/dbhg-configure.log" 2>&1 ||
    { cat "$dir/dbhg-configure.log" >&2; dbhg_die "cmake configure failed (log: $dir/dbhg-configure.log)"; }
  dbhg_log "building $dir"
  local targets=()
  for t in ${DBHG_BUILD_TARGETS:-}; do targets+=(--target "$t"); done
  cmake --build "$dir" -j "$(nproc)" "${targets[@]}" || dbhg_die "build failed in $dir"
}
