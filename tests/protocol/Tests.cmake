# Protocol tier: decoder/encoder tests, no GL, no server (the tests against a
# real server on loopback come with the server).
add_executable(obscura_protocol_tests)
target_link_libraries(obscura_protocol_tests PRIVATE obscura_protocol obscura_warnings
    GTest::gtest_main ZLIB::ZLIB)
target_compile_definitions(obscura_protocol_tests PRIVATE
    OBSCURA_PROTOCOL_SCHEMA="${CMAKE_SOURCE_DIR}/protocol/schema/obscura-protocol.schema.json"
    OBSCURA_PROTOCOL_SPEC="${CMAKE_SOURCE_DIR}/protocol/PROTOCOL.md")
target_sources(obscura_protocol_tests PRIVATE
    protocol/ChecksumAndBytesTest.cpp
    protocol/ClientMessageDecoderTest.cpp
    protocol/FrameHeaderTest.cpp
    protocol/HandshakeTest.cpp
    protocol/PacsMessageTest.cpp
    protocol/PresetMessageTest.cpp
    protocol/ParameterValidationTest.cpp
    protocol/ProtocolSamples.cpp
    protocol/RoundTripTest.cpp
    protocol/SchemaConsistencyTest.cpp
    protocol/SchemaSubsetValidator.cpp
    protocol/ServerMessageDecoderTest.cpp
    protocol/UploadChunkFrameTest.cpp
    protocol/VideoMessageTest.cpp
    protocol/ViewMessageTest.cpp
)
gtest_discover_tests(obscura_protocol_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# Fuzz smoke test: builds the libFuzzer target with clang in its own build
# dir (protocol sources only) and fuzzes briefly. Exit 77 (skipped) when clang
# or its libFuzzer runtime is missing; run-fuzz.sh says which package.
find_program(OBSCURA_CLANGXX clang++)
if(OBSCURA_CLANGXX)
    add_test(NAME ProtocolFuzzSmoke
        COMMAND ${CMAKE_COMMAND} -E env FUZZ_SECONDS=15
                FUZZ_BUILD_DIR=${CMAKE_BINARY_DIR}/protocol-fuzz
                ${CMAKE_SOURCE_DIR}/protocol/fuzz/run-fuzz.sh)
    set_tests_properties(ProtocolFuzzSmoke PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77
        LABELS "fuzz")
endif()
