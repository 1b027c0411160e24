#!/usr/bin/env bash
# Installs dependencies, builds, and starts obscura-server on the built-in
# demo volumes (demo:chest-ct, which the web client opens first, with its CT
# preset and dsat3d; demo:phantom, demo:cornell). OBSCURA_PORT picks the port
# (8080); OBSCURA_HOST the address (127.0.0.1). Ctrl-C stops it gracefully.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/deploy/install-deps.sh"
"$root/deploy/build.sh"
build="${OBSCURA_BUILD_DIR:-$root/build}"
port="${OBSCURA_PORT:-8080}"
host="${OBSCURA_HOST:-127.0.0.1}"
# glibc's malloc asks for transparent huge pages for its large mappings,
# llvmpipe's textures among them: 4 KiB page faults are dear on virtual
# machines (docs/large-volumes.md, "The open, faster"). A GLIBC_TUNABLES of
# the caller's own wins.
export GLIBC_TUNABLES="${GLIBC_TUNABLES:-glibc.malloc.hugetlb=1}"
echo "Open http://localhost:$port/ in a browser"
exec "$build/bin/obscura-server" --host "$host" --port "$port" --web-root "$root/client/web"
