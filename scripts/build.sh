#!/usr/bin/env bash
# Configures and builds Umbra (Release by default) into build/ (or $UMBRA_BUILD_DIR).
# Usage: scripts/build.sh [--sanitize] [extra cmake args...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${UMBRA_BUILD_DIR:-$root/build}"
args=(-DCMAKE_BUILD_TYPE=Release)
if [ "${1:-}" = "--sanitize" ]; then
  shift
  build="${UMBRA_BUILD_DIR:-$root/build-asan}"
  args=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DUMBRA_SANITIZE=ON -DUMBRA_BUILD_BENCH=OFF)
fi
"$root/scripts/install-deps.sh"
# Compiler cache shared by every checkout of the project (paths below the root are hashed relative).
export CCACHE_BASEDIR="$root"
cmake -S "$root" -B "$build" -G Ninja "${args[@]}" "$@" >/dev/null
cmake --build "$build" -j "$(nproc)"
echo "build: $build"
