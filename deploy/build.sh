#!/usr/bin/env bash
# Configures and builds into build/ (programs in build/bin/). Extra arguments
# go to CMake, e.g. -DOBSCURA_SANITIZE=address,undefined.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${OBSCURA_BUILD_DIR:-$root/build}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE="${OBSCURA_BUILD_TYPE:-RelWithDebInfo}" "$@"
cmake --build "$build" -j"$(nproc)"
