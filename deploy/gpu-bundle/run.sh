#!/usr/bin/env bash
# The GPU check, run from an unpacked obscura-gpu-bundle (made by
# deploy/gpu-check.sh) on a machine with an NVIDIA EGL driver and nothing to
# install: frame rates of phong, lightvol and vao at 1080p (obscura-bench),
# the eval harness's quick scenes (obscura-eval --quick), and the time to
# the first frame of a generated large volume (obscura-genvolume, then
# obscura-pyramid's conversion rate and obscura-render's first phong and
# lightvol frames). Prints one summary table; exits 1 if a step failed.
#
#   run.sh [--quick] [--device auto|surfaceless|N] [--work DIR] [--large PRESET] [--keep]
#
# --quick    small sizes everywhere (a minute on a CPU rasteriser): the
#            bundle's own test, not a measurement
# --device   EGL device for the GL programs (default: $OBSCURA_EGL_DEVICE or
#            auto, the first device that is not Mesa's software rasteriser,
#            else the surfaceless platform); the table names the GPU used
# --large    genvolume preset of the large volume: 1.5g (default), 4g, 16g
# --work     scratch directory (default: a fresh one under $TMPDIR), removed
#            afterwards unless --keep
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
quick=0
device="${OBSCURA_EGL_DEVICE:-auto}"
work=""
large="1.5g"
keep=0
while [ $# -gt 0 ]; do
    case "$1" in
        --quick) quick=1; shift ;;
        --device) device="$2"; shift 2 ;;
        --work) work="$2"; shift 2 ;;
        --large) large="$2"; shift 2 ;;
        --keep) keep=1; shift ;;
        -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
        *) echo "run.sh: unknown argument $1" >&2; exit 2 ;;
    esac
done
[ -n "$work" ] || work="$(mktemp -d "${TMPDIR:-/tmp}/obscura-gpu-check.XXXXXX")"
mkdir -p "$work"
log="$work/log"
: > "$log"

# The bundle's libraries first; the GL loaders and the NVIDIA driver are the
# host's. Only a host without any libEGL.so.1 gets the bundled glvnd loader.
hostHas() {
    ldconfig -p 2>/dev/null | grep -q " $1 " && return 0
    for d in /usr/lib/x86_64-linux-gnu /lib/x86_64-linux-gnu /usr/lib64 /lib64 /usr/lib; do
        [ -e "$d/$1" ] && return 0
    done
    return 1
}
libs="$here/lib"
if ! hostHas libEGL.so.1; then
    libs="$libs:$here/lib/glvnd"
    echo "run.sh: no libEGL.so.1 on this host; using the bundled glvnd loader" | tee -a "$log"
fi
export LD_LIBRARY_PATH="$libs${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
# A container can carry NVIDIA's EGL library without glvnd's vendor file
# naming it (then EGL finds no device): name it here.
vendorFile=""
for d in /usr/share/glvnd/egl_vendor.d /etc/glvnd/egl_vendor.d; do
    [ -e "$d/10_nvidia.json" ] && vendorFile="$d/10_nvidia.json"
done
if [ -z "$vendorFile" ] && [ -z "${__EGL_VENDOR_LIBRARY_FILENAMES:-}" ] && hostHas libEGL_nvidia.so.0; then
    printf '{"file_format_version": "1.0.0", "ICD": {"library_path": "libEGL_nvidia.so.0"}}\n' \
        > "$work/10_nvidia.json"
    export __EGL_VENDOR_LIBRARY_FILENAMES="$work/10_nvidia.json"
    echo "run.sh: libEGL_nvidia.so.0 without a glvnd vendor file; using $work/10_nvidia.json" |
        tee -a "$log"
fi
built=$(awk '$1 == "glibc" {print $2}' "$here/MANIFEST" 2>/dev/null)
host=$(getconf GNU_LIBC_VERSION 2>/dev/null | awk '{print $2}')
if [ -n "$built" ] && [ -n "$host" ] &&
    [ "$(printf '%s\n%s\n' "$built" "$host" | sort -V | head -1)" != "$built" ]; then
    echo "run.sh: warning: built against glibc $built, this host has $host" | tee -a "$log"
fi

if [ "$quick" = 1 ]; then
    benchSize=192x108; benchVolume=demo:chest-ct:48; frames=3; warmup=1
    evalScenes=("$here/scenes/tiny.json"); largeArgs=(--dims 96 80 64 --type uint16)
    firstSize=192x108
else
    benchSize=1920x1080; benchVolume=demo:chest-ct; frames=30; warmup=5
    evalScenes=("$here"/scenes/*.json); largeArgs=(--preset "$large")
    firstSize=1920x1080
fi

rows=()
failed=0
row() { rows+=("$(printf '| %-34s | %-40s | %s |' "$1" "$2" "$3")"); }

# Where each program's libraries come from: the bundle, but for the host's
# GL loaders and glibc. Anything else from the host means the bundle is
# incomplete (it would fail where that library is missing).
if command -v ldd > /dev/null; then
    resolved=$(for p in "$here"/bin/*; do ldd "$p"; done | awk '$2 == "=>" {print $1, $3}' | sort -u)
    fromBundle=$(echo "$resolved" | awk -v b="$here/lib/" 'index($2, b) == 1' | wc -l)
    fromHost=$(echo "$resolved" | awk -v b="$here/lib/" 'index($2, b) != 1 {print $1}' |
                   sed 's/\.so.*//' | sort -u | tr '\n' ' ')
    strays=$(echo "$fromHost" | tr ' ' '\n' |
                 grep -Ev '^(libGL|libGLX|libGLdispatch|libEGL|libOpenGL|libc|libm|libmvec|libdl|libpthread|librt|libresolv|libutil|linux-vdso|ld-linux.*)?$' |
                 tr '\n' ' ')
    if [ -n "$strays" ]; then
        row "libraries" "host: $fromHost" "FAILED: not in the bundle: $strays"; failed=1
    else
        row "libraries" "$fromBundle from the bundle" "host: $fromHost"
    fi
fi
now() { date +%s.%N; }
seconds() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.2f", b - a}'; }
# Runs a step with its output in the log; false when it failed.
step() {
    echo "== $*" >> "$log"
    "$@" >> "$log" 2>&1
}

gpu=$(step "$here/bin/obscura-bench" --volume demo:phantom:32 --size 32x32 --frames 1 \
          --warmup 0 --no-compare --device "$device" && grep '^GPU: ' "$log" | tail -1)
[ -n "$gpu" ] || { gpu="no GL context (see $log)"; failed=1; }

# Frame rates: the median frame of an orbit, 1 degree per frame.
for method in phong lightvol vao; do
    if step "$here/bin/obscura-bench" --volume "$benchVolume" --size "$benchSize" \
        --method "$method" --frames "$frames" --warmup "$warmup" --no-compare --device "$device"; then
        ms=$(grep "^obscura method=$method " "$log" | tail -1 | sed 's/.*median_ms=\([0-9.]*\).*/\1/')
        row "bench $method" "$benchVolume $benchSize, $frames frames" \
            "$(awk -v m="$ms" 'BEGIN {printf "%.1f fps (median %.2f ms)", 1000 / m, m}')"
    else
        row "bench $method" "$benchVolume $benchSize" "FAILED"; failed=1
    fi
done

# lightvol's level from the image (on by default with a GPU) against the
# fixed resolution 0.5: the light volume's build per light change at 1080p.
for level in off on; do
    if step "$here/bin/obscura-bench" --volume "$benchVolume" --size "$benchSize" \
        --method lightvol --param "levelFromImage=$level" --frames 2 --warmup 0 --no-compare \
        --device "$device"; then
        line=$(grep "^obscura method=lightvol " "$log" | tail -1)
        first=$(echo "$line" | sed 's/.*max_ms=\([0-9.]*\).*/\1/')
        steady=$(echo "$line" | sed 's/.*min_ms=\([0-9.]*\).*/\1/')
        row "bench lightvol levelFromImage=$level" "$benchVolume $benchSize, 2 frames" \
            "first $first ms (builds the light volume), then $steady ms"
    else
        row "bench lightvol levelFromImage=$level" "$benchVolume $benchSize" "FAILED"; failed=1
    fi
done

# The eval harness's quick mode: per scene and method, GPU time and FLIP.
for scene in "${evalScenes[@]}"; do
    name=$(basename "$scene" .json)
    out="$work/eval-$name"
    if step "$here/bin/obscura-eval" --scenes "$scene" --data "$here/data" --out "$out" --quick \
        --device "$device" --lhist-cache none --frame-timeout-ms 600000; then
        while IFS=, read -r sc method setting gpuMs _wall _rmse _psnr _ssim flip rest; do
            status="${rest##*,}"
            row "eval $sc $method" "--quick, $setting" "gpu $gpuMs ms, FLIP $flip, $status"
        done < <(tail -n +2 "$out/results.csv")
    else
        row "eval $name" "--quick" "FAILED"; failed=1
    fi
done

# A large generated volume: its pyramid conversion rate and the time from
# starting obscura-render to its first frame written (load, structures, frame).
mkdir -p "$work/large"
t0=$(now)
if step "$here/bin/obscura-genvolume" "${largeArgs[@]}" --out "$work/large/"; then
    volume=$(find "$work/large" -maxdepth 1 -name '*.raw' | head -1)
    bytes=$(stat -c %s "$volume")
    what="$(basename "$volume" .raw | sed 's/^synthetic_//') ($(awk -v b="$bytes" \
        'BEGIN {if (b >= 2^30) printf "%.2f GiB", b / 2^30; else printf "%.2f MiB", b / 2^20}'))"
    row "genvolume" "$what" "$(seconds "$t0" "$(now)") s"
    t0=$(now)
    if step "$here/bin/obscura-pyramid" "$volume" "$work/large/volume.obpyr"; then
        s=$(seconds "$t0" "$(now)")
        row "pyramid" "$what" "$s s, $(awk -v b="$bytes" -v s="$s" 'BEGIN {printf "%.0f MB/s", b / 1e6 / s}')"
    else
        row "pyramid" "$what" "FAILED"; failed=1
    fi
    rm -f "$work/large/volume.obpyr"
    for method in phong lightvol; do
        t0=$(now)
        if step "$here/bin/obscura-render" --volume "$volume" --size "$firstSize" --method "$method" \
            --device "$device" --frame-timeout-ms 600000 --lhist-cache none \
            --out "$work/large/first-$method.png"; then
            load=$(grep "^wrote .*first-$method.png" "$log" | sed 's/.*: load \([0-9.]*\) ms.*/\1/')
            row "first frame $method" "$what, $firstSize" \
                "$(seconds "$t0" "$(now)") s (load $(awk -v l="$load" 'BEGIN {printf "%.1f", l / 1000}') s)"
        else
            row "first frame $method" "$what, $firstSize" "FAILED"; failed=1
        fi
    done
else
    row "genvolume" "${largeArgs[*]}" "FAILED"; failed=1
fi

echo
echo "obscura GPU check ($(awk '$1 == "commit" {print $2}' "$here/MANIFEST" 2>/dev/null), $(date -u +%Y-%m-%dT%H:%M:%SZ)$([ "$quick" = 1 ] && echo ', --quick'))"
echo "$gpu"
printf '| %-34s | %-40s | %s |\n' check setting result
printf '|%s|%s|%s|\n' "$(printf -- '-%.0s' {1..36})" "$(printf -- '-%.0s' {1..42})" "--------"
printf '%s\n' "${rows[@]}"
echo "log: $log"
if [ "$keep" = 0 ]; then
    rm -rf "$work/large" "$work"/eval-*
    echo "(scratch removed; the log stays)"
fi
exit "$failed"
