# Native client tier (docs/native-client.md). *Test: CPU only (3D-mouse
# report parser, axis mapping, camera, script parser). *GLTest: obscura-client
# against a real obscura-server child process; the window tests run on an
# Xvfb they start themselves and are skipped (exit 77) only without Xvfb.
add_executable(obscura_native_unit_tests native/SpaceMouseReportTest.cpp native/FrameRateTest.cpp
    native/SixDofMappingTest.cpp native/ScriptTest.cpp native/UdevRulesTest.cpp
    native/OrientationCubeTest.cpp native/BitRateTest.cpp native/StreamDecoderTest.cpp)
target_link_libraries(obscura_native_unit_tests PRIVATE obscura_native_core obscura_warnings
    GTest::gtest_main)
target_compile_definitions(obscura_native_unit_tests PRIVATE
    OBSCURA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(obscura_native_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

add_executable(obscura_native_client_tests native/NativeClientGLTest.cpp
    server/ServerProcess.cpp)
target_include_directories(obscura_native_client_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/server)
find_package(X11 REQUIRED)
target_link_libraries(obscura_native_client_tests PRIVATE obscura_native_core obscura_client
    obscura_warnings GTest::gtest_main X11::X11)
target_compile_definitions(obscura_native_client_tests PRIVATE
    OBSCURA_SERVER_BINARY="$<TARGET_FILE:obscura-server>"
    OBSCURA_CLIENT_BINARY="$<TARGET_FILE:obscura-client>")
add_dependencies(obscura_native_client_tests obscura-server obscura-client)
foreach(test WindowShowsTheServersFrameExactlyWithPng WindowShowsTheServersFrameWithinJpegError
        WindowMouseDragAndKeysDriveTheCamera
        HeadlessScriptSavesDecodableFrames HeadlessScriptFailsOnAServerError
        HeadlessScriptTakesTheServersPresets
        HeadlessScriptRefusesABadScriptBeforeConnecting
        HeadlessScriptDecodesH264WithinItsErrorOfTheRawRender
        StreamDecoderAsksForAKeyframeAfterAGapAndRecovers
        WindowShowsH264FramesThenTheLosslessStill)
    add_test(NAME NativeClientGLTest.${test}
        COMMAND obscura_native_client_tests --gtest_filter=NativeClientGLTest.${test})
    set_tests_properties(NativeClientGLTest.${test} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
endforeach()
