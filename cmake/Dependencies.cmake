# Every third-party dependency, found once (Debian 12 packages, see
# deploy/install-deps.sh).
find_package(PkgConfig REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(glm REQUIRED)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(spdlog REQUIRED)
find_package(DCMTK REQUIRED)
find_package(CLI11 REQUIRED)
# libcrypto: SHA-256 of uploads; libssl: the server's optional TLS (libssl-dev).
find_package(OpenSSL REQUIRED COMPONENTS Crypto SSL)
# Debian's OpenImageIOConfig.cmake names a non-existent OpenCV include path;
# its pkg-config file is clean.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
add_library(obscura::oiio ALIAS PkgConfig::OIIO)
# libtiff: the TIFF stack loader (server/volume/TiffFile.h says why not OIIO).
pkg_check_modules(TIFF REQUIRED IMPORTED_TARGET libtiff-4)
add_library(obscura::tiff ALIAS PkgConfig::TIFF)
# zstd: the bricked pyramid cache of large volumes (docs/large-volumes.md).
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
add_library(obscura::zstd ALIAS PkgConfig::ZSTD)
# FFmpeg: H.264 video frames (server/encode/VideoEncoder, the CLI's decoder;
# docs/streaming.md). Debian's libavcodec carries libx264 and h264_nvenc.
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavcodec libavutil libswscale)
add_library(obscura::libav ALIAS PkgConfig::LIBAV)
