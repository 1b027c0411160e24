# GL tier: needs a context (llvmpipe in CI).
add_executable(obscura_gl_tests)
target_link_libraries(obscura_gl_tests PRIVATE obscura_render obscura_warnings GTest::gtest
    obscura::oiio)
target_compile_definitions(obscura_gl_tests PRIVATE
    OBSCURA_DATA_DIR="${OBSCURA_DATA_DIR}"
    OBSCURA_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    OBSCURA_RENDER_BINARY="$<TARGET_FILE:obscura-render>")
# EvalRunnerGLTest runs obscura-render.
add_dependencies(obscura_gl_tests obscura-render)
target_include_directories(obscura_gl_tests PRIVATE ${CMAKE_SOURCE_DIR}/server
    ${CMAKE_SOURCE_DIR}/shaders ${CMAKE_CURRENT_SOURCE_DIR})
target_sources(obscura_gl_tests PRIVATE
    gl/GlTestMain.cpp
    gl/GlTestSupport.cpp
    support/GoldenImage.cpp
    gl/ShaderGLTest.cpp
    gl/RaycastGLTest.cpp
    gl/LhistGpuGLTest.cpp
    gl/ReconstructionGLTest.cpp
    gl/BandGLTest.cpp
    gl/SweepGLTest.cpp
    gl/ReferenceGLTest.cpp
    gl/SatGLTest.cpp
    gl/Dsat3dGLTest.cpp
    gl/VomGLTest.cpp
    gl/LightVolumeGLTest.cpp
    gl/LightVolumeStepsGLTest.cpp
    gl/MdosGLTest.cpp
    gl/VaoGLTest.cpp
    gl/VaoMeshGLTest.cpp
    gl/LhistGLTest.cpp
    gl/ReferenceBleedGLTest.cpp
    gl/VaoMeshSceneGLTest.cpp
    gl/EvalRunnerGLTest.cpp
    gl/BoundedLoopsGLTest.cpp
    gl/ArtifactGLTest.cpp
    gl/PlaneOutlineGLTest.cpp
    gl/BrickedGLTest.cpp
    gl/GradientSourceGLTest.cpp
    gl/GradientStepsGLTest.cpp
    gl/Dsat3dLevelGLTest.cpp
)
gtest_discover_tests(obscura_gl_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
