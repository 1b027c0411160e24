# obscura-client, the native viewer (docs/native-client.md). Depends on the
# client library and the protocol only, never on server/.
find_package(glfw3 REQUIRED)
find_package(Threads REQUIRED)
# Debian's libimgui-dev ships one static library with the GLFW and OpenGL3
# backends inside, and a pkg-config file (which pulls in stb).
pkg_check_modules(NATIVE_IMGUI REQUIRED IMPORTED_TARGET imgui)
pkg_check_modules(NATIVE_USB REQUIRED IMPORTED_TARGET libusb-1.0)
pkg_check_modules(NATIVE_PNG REQUIRED IMPORTED_TARGET libpng)

# Everything without a window or a USB device, shared with tests/native.
add_library(obscura_native_core STATIC
    FrameImage.cpp
    OrbitCamera.cpp
    OrientationCube.cpp
    Script.cpp
    ScriptRunner.cpp
    SixDofMapping.cpp
    SpaceMouseReport.cpp
    StreamDecoder.cpp)
target_include_directories(obscura_native_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(obscura_native_core PUBLIC obscura_client obscura_protocol
    PRIVATE obscura_warnings PkgConfig::NATIVE_PNG)

add_executable(obscura-client
    ControlPanel.cpp
    FrameTexture.cpp
    OrientationOverlay.cpp
    RemoteSession.cpp
    SpaceMouseInput.cpp
    ViewerApp.cpp
    main.cpp)
target_link_libraries(obscura-client PRIVATE obscura_native_core obscura_warnings
    PkgConfig::NATIVE_IMGUI glfw OpenGL::GL PkgConfig::NATIVE_USB CLI11::CLI11
    Threads::Threads ${CMAKE_DL_LIBS})
