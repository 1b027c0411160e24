#!/usr/bin/env bash
# Packs the GPU check bundle (docs/large-volumes.md, "GPU check bundle"): a
# Release build of the benchmark and tools, the non-GL shared libraries they
# load (found by ldd), the eval scenes with their data, and run.sh, which
# measures on a machine with an NVIDIA EGL driver but no package registry
# and no network.
#
#   deploy/gpu-check.sh [--build-dir DIR] [--out DIR] [--data DIR] [--no-tar] [--jobs N]
#
# --build-dir DIR  reuse this build (its bin/ must hold the six programs);
#                  otherwise configure and build Release in build-gpu-check/
# --out DIR        where the bundle directory and its tarball go (build-gpu-check/)
# --data DIR       where the scenes' datasets are found (../shared/data of the repo)
# --no-tar         leave only the directory (no obscura-gpu-bundle.tar.gz)
# --self-test      then unpack the tarball into a fresh directory and run its
#                  run.sh --quick there with no LD_LIBRARY_PATH of ours: every
#                  row of the table must be there and none FAILED (llvmpipe
#                  will do; about a minute)
#
# The GL libraries (libGL, libEGL, libGLX, libGLdispatch, libOpenGL), NVIDIA's
# and CUDA's, glibc (libc, libm, ld-linux and its other parts) are NOT bundled: the host's must be
# used, or its NVIDIA EGL driver would not be found. A copy of the
# vendor-neutral GL loaders (glvnd) goes to lib/glvnd/, which run.sh adds only
# when the host has no libEGL.so.1 of its own.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build=""
out="$root/build-gpu-check"
data="$root/../shared/data"
tar=1
selfTest=0
jobs="${OBSCURA_JOBS:-2}"
while [ $# -gt 0 ]; do
    case "$1" in
        --build-dir) build="$2"; shift 2 ;;
        --out) out="$2"; shift 2 ;;
        --data) data="$2"; shift 2 ;;
        --no-tar) tar=0; shift ;;
        --self-test) selfTest=1; shift ;;
        --jobs) jobs="$2"; shift 2 ;;
        -h|--help) sed -n '2,24p' "$0"; exit 0 ;;
        *) echo "gpu-check.sh: unknown argument $1" >&2; exit 2 ;;
    esac
done

programs=(obscura-bench obscura-eval obscura-render obscura-server obscura-genvolume obscura-pyramid)
# The eval scenes run.sh measures (tiny alone with --quick) and the GL-free
# libraries never to bundle.
scenes=(tiny chest-ct bonsai)
# glibc is one piece with the host's loader: all its parts stay the host's.
excluded='/(libGL|libGLX[^/.]*|libGLdispatch|libEGL[^/.]*|libOpenGL|libnvidia[^/]*|libcuda[^/.]*|libc|libm|libmvec|libdl|libpthread|librt|libresolv|libutil|ld-linux[^/]*)\.so'
glvnd=(libEGL.so.1 libGLdispatch.so.0 libOpenGL.so.0 libGLX.so.0 libGL.so.1)

if [ -z "$build" ]; then
    build="$out/build"
    launcher=()
    if command -v ccache > /dev/null; then
        launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
    fi
    cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}"
    cmake --build "$build" -j"$jobs" --target "${programs[@]}"
fi
for p in "${programs[@]}"; do
    [ -x "$build/bin/$p" ] || { echo "gpu-check.sh: $build/bin/$p is missing" >&2; exit 1; }
done

bundle="$out/obscura-gpu-bundle"
rm -rf "$bundle"
mkdir -p "$bundle/bin" "$bundle/lib/glvnd" "$bundle/scenes" "$bundle/data"

# Programs, without debug sections (they are most of a RelWithDebInfo binary).
for p in "${programs[@]}"; do
    cp "$build/bin/$p" "$bundle/bin/$p"
    if command -v strip > /dev/null; then strip --strip-debug "$bundle/bin/$p"; fi
done

# Every shared library the programs load, but the GL ones and glibc. A
# library ldd cannot find fails the pack: the bundle would fail on the GPU.
missing=$(for p in "${programs[@]}"; do ldd "$build/bin/$p"; done | grep 'not found' || true)
if [ -n "$missing" ]; then
    echo "gpu-check.sh: unresolved libraries:" >&2
    echo "$missing" >&2
    exit 1
fi
for p in "${programs[@]}"; do ldd "$build/bin/$p"; done |
    awk '$2 == "=>" && $3 ~ /^\// {print $3}' | sort -u | grep -Ev "$excluded" |
    while read -r lib; do cp -L "$lib" "$bundle/lib/$(basename "$lib")"; done
# The glvnd loaders as a fallback only (see run.sh); never the vendor libraries.
for name in "${glvnd[@]}"; do
    # awk reads all of it: an early exit would kill ldconfig (pipefail).
    found=$(ldconfig -p 2>/dev/null | awk -v n="$name" '$1 == n && !f {print $NF; f = 1}' || true)
    if [ -n "$found" ]; then cp -L "$found" "$bundle/lib/glvnd/$name"; fi
done

# Scenes and the data files they name (demo: volumes are built in).
for s in "${scenes[@]}"; do
    cp "$root/tests/scenes/$s.json" "$bundle/scenes/"
    dataset=$(sed -n 's/^ *"dataset": *"\([^"]*\)".*/\1/p' "$root/tests/scenes/$s.json")
    case "$dataset" in
        demo:*|"") ;;
        *)
            if [ ! -e "$data/$dataset" ]; then
                echo "gpu-check.sh: scene $s needs $data/$dataset" >&2
                exit 1
            fi
            cp -r "$data/$dataset" "$bundle/data/" ;;
    esac
done
# The shaders are embedded in the programs; the sources travel for reference.
cp -r "$root/shaders" "$bundle/shaders"
cp "$root/deploy/gpu-bundle/run.sh" "$bundle/run.sh"
chmod +x "$bundle/run.sh"
{
    echo "commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)"
    echo "built $(date -u +%Y-%m-%dT%H:%M:%SZ) on $(uname -srm)"
    echo "glibc $(getconf GNU_LIBC_VERSION | awk '{print $2}')"
    echo "libraries $(find "$bundle/lib" -maxdepth 1 -name '*.so*' | wc -l)"
} > "$bundle/MANIFEST"

if [ "$tar" = 1 ]; then
    tar -C "$out" -czf "$out/obscura-gpu-bundle.tar.gz" obscura-gpu-bundle
    echo "bundle: $out/obscura-gpu-bundle.tar.gz ($(du -h "$out/obscura-gpu-bundle.tar.gz" | cut -f1))"
else
    echo "bundle: $bundle ($(du -sh "$bundle" | cut -f1))"
fi
echo "on the GPU machine: tar xzf obscura-gpu-bundle.tar.gz && obscura-gpu-bundle/run.sh"

if [ "$selfTest" = 1 ]; then
    [ "$tar" = 1 ] || { echo "gpu-check.sh: --self-test needs the tarball" >&2; exit 2; }
    fresh=$(mktemp -d "${TMPDIR:-/tmp}/obscura-gpu-selftest.XXXXXX")
    tar -C "$fresh" -xzf "$out/obscura-gpu-bundle.tar.gz"
    status=0
    (cd "$fresh" && env -u LD_LIBRARY_PATH obscura-gpu-bundle/run.sh --quick \
        --work "$fresh/work") | tee "$fresh/table" || status=$?
    for check in libraries "bench phong" "bench lightvol" "bench vao" "eval tiny phong" \
        genvolume pyramid "first frame phong" "first frame lightvol"; do
        grep -q "^| $check " "$fresh/table" || { echo "self-test: no row '$check'" >&2; status=1; }
    done
    if grep -q FAILED "$fresh/table"; then status=1; fi
    [ "$status" = 0 ] && rm -rf "$fresh" && echo "self-test: passed"
    [ "$status" = 0 ] || echo "self-test: FAILED (kept $fresh)" >&2
    exit "$status"
fi
