#!/usr/bin/env bash
# One command for everything: installs dependencies, builds, runs the whole
# suite (CPU unit tests, GL tests on llvmpipe or the GPU) and prints the
# ctest summary. Exit status is non-zero on any failure.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/deploy/install-deps.sh"
(cd "$root/tests/web" && npm ci --no-audit --no-fund)  # playwright-core for the browser tests
"$root/deploy/build.sh" "$@"
build="${OBSCURA_BUILD_DIR:-$root/build}"
cd "$build"
ctest --output-on-failure -j"$(nproc)" --timeout 900
