# Protocol tier: decoder/encoder tests, no GL, no server.
add_executable(obscura_protocol_tests)
target_link_libraries(obscura_protocol_tests PRIVATE obscura_protocol obscura_warnings
    GTest::gtest_main ZLIB::ZLIB)
target_compile_definitions(obscura_protocol_tests PRIVATE
    OBSCURA_PROTOCOL_SCHEMA="${CMAKE_SOURCE_DIR}/protocol/schema/obscura-protocol.schema.json"
    OBSCURA_PROTOCOL_SPEC="${CMAKE_SOURCE_DIR}/protocol/PROTOCOL.md")
target_sources(obscura_protocol_tests PRIVATE
    protocol/PlaceholderTest.cpp
)
gtest_discover_tests(obscura_protocol_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
