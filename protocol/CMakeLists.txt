# The wire protocol library: message types, JSON encode/decode with
# validation, binary frame and upload-chunk headers, limits. It depends on
# nothing of ours (no GL, no server, no sockets) so the server, the C++ client
# and the fuzzer all link the same decoder. PROTOCOL.md is the normative spec.
# Standalone configure (cmake -S protocol) is what the fuzz script uses: clang,
# sanitizers, and none of the GL/DCMTK dependencies of the full project.
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
    cmake_minimum_required(VERSION 3.25)
    project(ObscuraProtocol LANGUAGES CXX)
    set(CMAKE_CXX_STANDARD 20)
    set(CMAKE_CXX_STANDARD_REQUIRED ON)
    set(CMAKE_CXX_EXTENSIONS OFF)
    find_package(nlohmann_json REQUIRED)
    add_library(obscura_warnings INTERFACE)
    target_compile_options(obscura_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
        -Wold-style-cast -Wcast-align -Woverloaded-virtual -Werror)
endif()

add_library(obscura_protocol STATIC)
target_include_directories(obscura_protocol PUBLIC include PRIVATE src)
# Messages carry opaque JSON (method schemas, method parameters), so the JSON
# type is part of the public API.
target_link_libraries(obscura_protocol PUBLIC nlohmann_json::nlohmann_json
    PRIVATE obscura_warnings)
include(src/Sources.cmake)

# Fuzzing needs libFuzzer, which only clang provides; the main build uses GCC.
# protocol/fuzz/run-fuzz.sh configures a separate clang build with this on.
option(OBSCURA_FUZZ "Build the libFuzzer protocol decoder fuzzer (clang only)" OFF)
if(OBSCURA_FUZZ)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
        add_subdirectory(fuzz)
    else()
        message(WARNING "OBSCURA_FUZZ needs clang (libFuzzer); skipped with ${CMAKE_CXX_COMPILER_ID}")
    endif()
endif()
