# Client library (depends on protocol/ and Boost.Beast only, never on
# server/). Native client and CLI will join it here.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(CLIENT_TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
add_library(obscura_client STATIC lib/Client.cpp lib/VideoDecoder.cpp)
target_include_directories(obscura_client PUBLIC lib/include)
target_link_libraries(obscura_client PUBLIC obscura_protocol Boost::headers Threads::Threads
    PRIVATE obscura_warnings PkgConfig::CLIENT_TURBOJPEG obscura::libav)

# obscura-cli: scripted sessions, the latency benchmark and its fairness
# variant with heavy neighbours (docs/cli.md).
add_executable(obscura-cli cli/CliMain.cpp cli/CliOptions.cpp cli/ScriptRunner.cpp cli/LatencyBench.cpp
    cli/HeavyClient.cpp cli/FairnessBench.cpp cli/StreamBench.cpp cli/Ssim.cpp)
# obscura_native_core: its frame decoders (PNG), no window.
target_link_libraries(obscura-cli PRIVATE obscura_client obscura_native_core obscura_warnings)

# obscura-soak: polite and hostile clients against a live server for a set
# time (docs/security.md); a benchmark, not a test.
add_executable(obscura-soak cli/SoakMain.cpp cli/HostileClient.cpp)
target_link_libraries(obscura-soak PRIVATE obscura_client CLI11::CLI11 obscura_warnings)
add_subdirectory(native)
