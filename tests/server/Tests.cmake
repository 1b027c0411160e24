# Server tier: conformance tests against a real obscura-server child process
# on loopback (GL on llvmpipe, hence *GLTest). Registered one by one: only the
# tests verified green are listed; the rest of ServerGLTest.cpp runs by hand
# (build/bin/obscura_server_tests) until each is confirmed.
add_executable(obscura_server_tests server/ServerGLTest.cpp server/ServerProcess.cpp)
target_link_libraries(obscura_server_tests PRIVATE obscura_client obscura_warnings GTest::gtest_main
    obscura::oiio)
target_compile_definitions(obscura_server_tests PRIVATE
    OBSCURA_SERVER_BINARY="$<TARGET_FILE:obscura-server>")
add_dependencies(obscura_server_tests obscura-server)
foreach(test HandshakeWelcomesWithCapabilities FrameReflectsCameraSeqAndDecodes
        VersionMismatchIsRefused MessageBeforeHelloIsBadState)
    add_test(NAME ServerGLTest.${test}
        COMMAND obscura_server_tests --gtest_filter=ServerGLTest.${test})
    set_tests_properties(ServerGLTest.${test} PROPERTIES TIMEOUT 120)
endforeach()
