# libFuzzer target: arbitrary bytes as a client JSON message, a server JSON
# message, a binary frame header and a binary upload chunk.
add_executable(obscura_protocol_fuzz FuzzDecode.cpp)
target_compile_options(obscura_protocol_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(obscura_protocol_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(obscura_protocol_fuzz PRIVATE obscura_protocol obscura_warnings)
set_target_properties(obscura_protocol_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
