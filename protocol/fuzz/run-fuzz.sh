#!/usr/bin/env bash
# Builds the protocol decoder fuzzer with clang (libFuzzer + ASan + UBSan) in
# its own build dir, configuring protocol/ standalone so none of the GL/DCMTK
# dependencies are needed, then fuzzes for a bounded time.
#   FUZZ_SECONDS   run time (default 20)
#   FUZZ_BUILD_DIR build dir (default <repo>/build-fuzz)
#   FUZZ_JOBS      parallel compile jobs (default 2)
# Exits non-zero when the build fails or the fuzzer finds a crash (the
# reproducer is left in the build dir as crash-*/leak-*/timeout-*), and 77
# (ctest's "skipped") when clang or libFuzzer is not installed.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
build="${FUZZ_BUILD_DIR:-$repo/build-fuzz}"
seconds="${FUZZ_SECONDS:-20}"
jobs="${FUZZ_JOBS:-2}"

if ! command -v clang++ >/dev/null 2>&1; then
    echo "run-fuzz: clang++ not found; install the Debian package 'clang'" >&2
    exit 77
fi
# libFuzzer ships in compiler-rt, a separate Debian package from clang.
probe="$(mktemp -d)"
trap 'rm -rf "$probe"' EXIT
printf 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }\n' \
    >"$probe/probe.cpp"
if ! clang++ -fsanitize=fuzzer "$probe/probe.cpp" -o "$probe/probe" >"$probe/log" 2>&1; then
    echo "run-fuzz: clang cannot link -fsanitize=fuzzer: the libFuzzer runtime is missing." >&2
    echo "run-fuzz: install the Debian package 'libclang-rt-14-dev' (matching your clang)." >&2
    cat "$probe/log" >&2
    exit 77
fi

mkdir -p "$build"
cmake -S "$repo/protocol" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DOBSCURA_FUZZ=ON \
    "-DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all" \
    >"$build/configure.log" 2>&1 || { cat "$build/configure.log" >&2; exit 1; }
cmake --build "$build" --target obscura_protocol_fuzz -j "$jobs"

# The fuzzer writes new inputs to the first corpus dir: keep the seeds in the
# source tree untouched and grow a copy in the build dir.
mkdir -p "$build/corpus"
cp -n "$here"/corpus/* "$build/corpus/" 2>/dev/null || true
cd "$build"
echo "run-fuzz: fuzzing for ${seconds}s"
UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    "$build/bin/obscura_protocol_fuzz" -max_total_time="$seconds" -max_len=4096 -timeout=10 \
    -rss_limit_mb=2048 -print_final_stats=1 "$build/corpus"
