#!/usr/bin/env bash
# Configures and builds into build/ (programs in build/bin/). Extra arguments
# go to CMake, e.g. -DOBSCURA_SANITIZE=address,undefined.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${OBSCURA_BUILD_DIR:-$root/build}"
launcher=()
# ccache, where the machine has it, makes rebuilds of a clean clone cheap.
if command -v ccache > /dev/null; then
    launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE="${OBSCURA_BUILD_TYPE:-RelWithDebInfo}" \
    "${launcher[@]}" "$@"
cmake --build "$build" -j"$(nproc)"
