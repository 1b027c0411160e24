cmake_minimum_required(VERSION 3.25)
project(Obscura VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(OBSCURA_WERROR "Treat warnings as errors" ON)
option(OBSCURA_BUILD_TESTS "Build the test suite" ON)
set(OBSCURA_SANITIZE "" CACHE STRING "Sanitizers, e.g. address,undefined")
set(OBSCURA_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Directory with the shared test volumes")

# Warnings live in an INTERFACE target that every project target links.
add_library(obscura_warnings INTERFACE)
target_compile_options(obscura_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
    -Wimplicit-fallthrough)
if(OBSCURA_WERROR)
    target_compile_options(obscura_warnings INTERFACE -Werror)
    # GCC 12 at -O2 reports std::vector growth after insert() as a buffer
    # overflow and inlined aggregate copies as uninitialised (GCC bugs
    # 106199, 107138, 105562): keep those warnings, not errors.
    target_compile_options(obscura_warnings INTERFACE
        $<$<CXX_COMPILER_ID:GNU>:-Wno-error=stringop-overflow>
        $<$<CXX_COMPILER_ID:GNU>:-Wno-error=maybe-uninitialized>)
endif()

if(OBSCURA_SANITIZE)
    add_compile_options(-fsanitize=${OBSCURA_SANITIZE} -fno-omit-frame-pointer
        -fno-sanitize-recover=all)
    add_link_options(-fsanitize=${OBSCURA_SANITIZE})
endif()

include(cmake/Dependencies.cmake)
include(cmake/EmbedShaders.cmake)

add_subdirectory(protocol)
add_subdirectory(server)
add_subdirectory(client)

if(OBSCURA_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
