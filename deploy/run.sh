#!/usr/bin/env bash
# Installs dependencies, builds, and renders the built-in demo volumes.
# (Starts obscura-server once the server exists; see README "Status".)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/deploy/install-deps.sh"
"$root/deploy/build.sh"
build="${OBSCURA_BUILD_DIR:-$root/build}"
"$build/bin/obscura-render" --volume demo:phantom --tf generic --method phong \
    --camera orbit:30,20,2.6 --size 512x512 --out "$build/demo-phantom.png"
"$build/bin/obscura-render" --volume demo:cornell --tf cornell --method phong \
    --camera orbit:180,10,2.4 --light dir:0.4,-0.6,1 --size 512x512 --out "$build/demo-cornell.png"
echo "Rendered $build/demo-phantom.png and $build/demo-cornell.png"
