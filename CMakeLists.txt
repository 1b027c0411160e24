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
# "service" instruments only the code that reads hostile bytes (protocol,
# network, sessions, encoders, PACS, volume loaders) and leaves the render
# core plain: a sanitizer build in a third of the time, for the server tests.
set(OBSCURA_SANITIZE_SCOPE "all" CACHE STRING "Code the sanitizers instrument: all or service")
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

set(OBSCURA_SANITIZE_FLAGS -fsanitize=${OBSCURA_SANITIZE} -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
if(OBSCURA_SANITIZE)
    if(OBSCURA_SANITIZE_SCOPE STREQUAL "all")
        add_compile_options(${OBSCURA_SANITIZE_FLAGS})
    elseif(NOT OBSCURA_SANITIZE_SCOPE STREQUAL "service")
        message(FATAL_ERROR "OBSCURA_SANITIZE_SCOPE must be all or service")
    endif()
    add_link_options(-fsanitize=${OBSCURA_SANITIZE})
endif()

include(cmake/Dependencies.cmake)
include(cmake/EmbedShaders.cmake)

add_subdirectory(protocol)
add_subdirectory(server)
add_subdirectory(client)

if(OBSCURA_SANITIZE AND OBSCURA_SANITIZE_SCOPE STREQUAL "service")
    foreach(target obscura_protocol obscura_net obscura_server obscura_pacs obscura_util)
        target_compile_options(${target} PRIVATE ${OBSCURA_SANITIZE_FLAGS})
    endforeach()
    get_target_property(loaderSources obscura_render SOURCES)
    # The loaders and the pyramid cache's reader: what reads files a client
    # names or the server caches.
    list(FILTER loaderSources INCLUDE REGEX "^(volume|bricks)/")
    list(TRANSFORM loaderSources PREPEND "${CMAKE_SOURCE_DIR}/server/")
    set_source_files_properties(${loaderSources} DIRECTORY server
        PROPERTIES COMPILE_OPTIONS "${OBSCURA_SANITIZE_FLAGS}")
endif()

if(OBSCURA_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
