#!/usr/bin/env bash
# Builds the loader and mesh-parser fuzzers with clang (libFuzzer + ASan +
# UBSan) in their own build dir, configuring server/volume/fuzz standalone
# (the loader sources only, no GL), seeds them from the headers of the
# shared data (make-seeds.sh) and fuzzes each target for a bounded time.
#   FUZZ_SECONDS   run time per target (default 10)
#   FUZZ_TARGETS   which (default: raw nrrd nifti metaimage dicom tiff vtk vti stl obj)
#   FUZZ_BUILD_DIR build dir (default <repo>/build-loader-fuzz)
#   FUZZ_DATA_DIR  seed data (default <repo>/../shared/data)
#   FUZZ_JOBS      parallel compile jobs (default 2)
#   FUZZ_SEED      libFuzzer's -seed (default 1: the ctest smoke tries the
#                  same inputs on every run, so a red CI is reproducible;
#                  0: a new random seed, for longer campaigns)
# Prints "target: N execs, result" per target. Exits non-zero when the build
# fails or a fuzzer finds a crash (the reproducer stays in
# <build>/findings/<target>/), and 77 (ctest's "skipped") when clang or
# libFuzzer is not installed.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../../.." && pwd)"
build="${FUZZ_BUILD_DIR:-$repo/build-loader-fuzz}"
seconds="${FUZZ_SECONDS:-10}"
targets="${FUZZ_TARGETS:-raw nrrd nifti metaimage dicom tiff vtk vti stl obj}"
data="${FUZZ_DATA_DIR:-$repo/../shared/data}"
jobs="${FUZZ_JOBS:-2}"
seed="${FUZZ_SEED:-1}"

if ! command -v clang++ >/dev/null 2>&1; then
    echo "run-fuzz: clang++ not found; install the Debian package 'clang'" >&2
    exit 77
fi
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
launcher=()
if command -v ccache >/dev/null 2>&1; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ "${launcher[@]}" \
    "-DCMAKE_CXX_FLAGS=-fsanitize=address,undefined -fno-sanitize-recover=all" \
    >"$build/configure.log" 2>&1 || { cat "$build/configure.log" >&2; exit 1; }
build_targets=()
for t in $targets; do build_targets+=("fuzz_$t"); done
cmake --build "$build" --target "${build_targets[@]}" -j "$jobs"

# Seeds are regenerated each run; the corpus the fuzzers grow stays in the build dir.
"$here/make-seeds.sh" "$data" "$build/seeds" >/dev/null
status=0
for t in $targets; do
    mkdir -p "$build/corpus/$t" "$build/findings/$t"
    # Leak checking is off for the DICOM target: DCMTK keeps global
    # dictionaries that look like leaks at exit.
    leaks=1
    case "$t" in dicom) leaks=0 ;; esac
    set +e
    (cd "$build/findings/$t" &&
        ASAN_OPTIONS="detect_leaks=$leaks:allocator_may_return_null=0" \
        UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
        "$build/bin/fuzz_$t" -max_total_time="$seconds" -seed="$seed" -max_len=65536 -timeout=10 \
            -rss_limit_mb=2048 -malloc_limit_mb=160 -print_final_stats=1 \
            "$build/corpus/$t" "$build/seeds/$t" >"$build/findings/$t/log" 2>&1)
    rc=$?
    set -e
    execs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$build/findings/$t/log" |
        grep -o '[0-9]*$' || echo '?')"
    if [ "$rc" -eq 0 ]; then
        echo "run-fuzz: $t: $execs execs in ${seconds}s, no findings"
    else
        echo "run-fuzz: $t: FINDING after $execs execs (exit $rc); see $build/findings/$t/log"
        grep -E 'ERROR|SUMMARY|==[0-9]+==|Test unit written' "$build/findings/$t/log" | head -20 >&2
        status=1
    fi
done
exit "$status"
