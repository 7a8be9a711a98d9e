#!/usr/bin/env bash
# Build the psp_ros_msgs interface package (msg_schemas/) with plain cmake and
# install it into the prefix of the venv given as the only argument:
#
#   bash scripts/build_msgs.sh .venv
#
# The ROS 2 wheels install their ament prefix into the venv itself
# (VENV/share/ament_index, VENV/share/<pkg>/cmake, VENV/lib), so the venv is both
# where the generators are found and where the package is installed. Re-running
# reuses msg_schemas/build (git-ignored): only what changed is regenerated.
set -euo pipefail

die() {
  echo "build_msgs.sh: error: $*" >&2
  exit 1
}

[[ $# -eq 1 ]] || die "usage: $0 VENV_DIR"
[[ -d "$1" ]] || die "venv directory '$1' does not exist (run 'make setup' first)"

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SRC="$ROOT/msg_schemas"
BUILD="$SRC/build"
LOG="$BUILD/build_msgs.log"
VENV="$(cd "$1" && pwd)"
PY="$VENV/bin/python"

[[ -x "$PY" ]] || die "no Python interpreter at $PY"
command -v cmake >/dev/null || die "cmake not found on PATH"
for pkg in ament_cmake_core rosidl_default_generators std_msgs; do
  [[ -f "$VENV/share/$pkg/cmake/${pkg}Config.cmake" ]] \
    || die "$pkg is not installed in $VENV (install requirements.lock first)"
done

# A build directory configured for another venv caches that venv's paths.
if [[ -f "$BUILD/CMakeCache.txt" ]] \
  && ! grep -qxF "CMAKE_INSTALL_PREFIX:PATH=$VENV" "$BUILD/CMakeCache.txt"; then
  echo "build_msgs.sh: $BUILD was configured for another prefix; starting afresh"
  rm -rf "$BUILD"
fi
mkdir -p "$BUILD"
: >"$LOG"

# Runs one step with its output in the log; on failure shows the end of the log.
step() {
  local what="$1"
  shift
  echo "build_msgs.sh: $what"
  if ! "$@" >>"$LOG" 2>&1; then
    tail -n 40 "$LOG" >&2
    die "$what failed (full log: $LOG)"
  fi
}

# The generators are Python programs run by cmake: they must run with the venv's
# interpreter, which is found first on PATH and named explicitly for FindPython3.
export PATH="$VENV/bin:$PATH"
export AMENT_PREFIX_PATH="$VENV"
export CMAKE_PREFIX_PATH="$VENV"

generator=()
if [[ ! -f "$BUILD/CMakeCache.txt" ]] && command -v ninja >/dev/null; then
  generator=(-G Ninja)
fi

step "configuring psp_ros_msgs in $BUILD" \
  cmake -S "$SRC" -B "$BUILD" "${generator[@]}" \
  -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_INSTALL_PREFIX="$VENV" \
  -DPython3_EXECUTABLE="$PY" \
  -DBUILD_TESTING=OFF
step "building" cmake --build "$BUILD" --parallel "$(nproc 2>/dev/null || echo 2)"
step "installing into $VENV" cmake --install "$BUILD"
step "checking that psp_ros_msgs imports with $PY" \
  "$PY" -c "from psp_ros_msgs.msg import WorldState; WorldState.__class__.__import_type_support__(); assert WorldState._TYPE_SUPPORT is not None"
echo "build_msgs.sh: psp_ros_msgs installed into $VENV"
