#!/usr/bin/env bash
# Installs every Debian 12 package the build, the tests and the clients need.
# Idempotent: packages already present are skipped by apt. Run as root (or
# with sudo available).
set -euo pipefail

PACKAGES=(
    # toolchain
    build-essential cmake ninja-build pkg-config clang clang-format git ca-certificates
    # GPU context: EGL + OpenGL (Mesa llvmpipe here; NVIDIA's driver brings its own)
    libegl-dev libgl-dev libopengl-dev libegl-mesa0 libgl1-mesa-dri
    # libraries
    libglm-dev libopenimageio-dev openimageio-tools libturbojpeg0-dev libjpeg-turbo-progs
    libboost-dev libboost-system-dev nlohmann-json3-dev libspdlog-dev libfmt-dev libcli11-dev
    libdcmtk-dev libtiff-dev zlib1g-dev libzstd-dev libusb-1.0-0-dev libglfw3-dev libimgui-dev libssl-dev openssl
    # H.264 video frames: FFmpeg's codec library (with libx264) and its scaler
    libavcodec-dev libavutil-dev libswscale-dev libx264-dev
    # tests and benchmarks
    libgtest-dev libgmock-dev libbenchmark-dev
    # a real PACS for the PACS round-trip tests (tests/pacs, docs/pacs.md):
    # Orthanc with its DICOMweb plugin (QIDO-RS, WADO-RS; C-FIND/C-GET built in)
    orthanc orthanc-dicomweb
    # browser tests (Playwright drives Debian's chromium; no browser download)
    # and the native client's window tests under a virtual X server
    chromium xvfb xauth
    # shaped-link tests (tests/net): network namespaces, tc tbf, nftables loss,
    # and the delay relay's interpreter
    iproute2 nftables python3
    # libFuzzer runtime for the protocol fuzz smoke test (clang -fsanitize=fuzzer)
    libclang-rt-14-dev
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

# Node.js and npm for the web client's tests: Debian's, unless the machine
# already has a Node.js with npm (a NodeSource nodejs conflicts with Debian's npm).
if ! command -v npm >/dev/null 2>&1; then PACKAGES+=(nodejs npm); fi

missing=()
for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
    echo "install-deps: all ${#PACKAGES[@]} packages present"
    exit 0
fi
echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
