find_package(GTest REQUIRED)
include(GoogleTest)

# Test tiers (STYLE.md 13): *Test needs only the CPU, *GLTest needs a GL context.
add_executable(obscura_unit_tests)
target_link_libraries(obscura_unit_tests PRIVATE obscura_render obscura_warnings GTest::gtest_main
    ZLIB::ZLIB ${DCMTK_LIBRARIES} obscura::oiio obscura::tiff)
target_compile_definitions(obscura_unit_tests PRIVATE
    OBSCURA_DATA_DIR="${OBSCURA_DATA_DIR}"
    OBSCURA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# Tests may reach private render headers and the shared binding definitions.
target_include_directories(obscura_unit_tests PRIVATE ${CMAKE_SOURCE_DIR}/server
    ${CMAKE_SOURCE_DIR}/shaders ${CMAKE_CURRENT_SOURCE_DIR})
include(unit/Sources.cmake)
include(unit/RenderSources.cmake)
include(unit/LoaderFuzz.cmake)
gtest_discover_tests(obscura_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Access rules of the network service (origins, connection caps, share
# tokens, upload quotas, the send queue): CPU only, but they live in
# obscura_net and obscura_server.
add_executable(obscura_access_tests unit/AccessControlTest.cpp unit/ServiceConfigTest.cpp
    unit/BrickedCatalogTest.cpp
    unit/OutgoingQueueTest.cpp ${CMAKE_SOURCE_DIR}/server/app/ServiceConfig.cpp)
target_link_libraries(obscura_access_tests PRIVATE obscura_server obscura_warnings
    GTest::gtest_main)
target_include_directories(obscura_access_tests PRIVATE ${CMAKE_SOURCE_DIR}/server/app)
gtest_discover_tests(obscura_access_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# The render scheduler's rules on simulated time, the slice planner, the
# encoder pool's lanes and the refined still's mean: CPU only.
add_executable(obscura_scheduler_tests unit/FrameSchedulerTest.cpp unit/SlicePlannerTest.cpp
    unit/LinkAdaptationTest.cpp
    unit/EncoderPoolTest.cpp
    unit/StillAccumulationTest.cpp)
target_link_libraries(obscura_scheduler_tests PRIVATE obscura_server obscura_warnings
    GTest::gtest_main)
gtest_discover_tests(obscura_scheduler_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

# H.264 frames: encoder (server) against decoder (client), and the encoder
# pool's per-session order: CPU only.
add_executable(obscura_video_tests unit/VideoEncoderTest.cpp)
target_link_libraries(obscura_video_tests PRIVATE obscura_server obscura_client obscura_warnings
    GTest::gtest_main)
gtest_discover_tests(obscura_video_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

include(gl/Tests.cmake)

# Protocol tier: decoder/encoder tests, no GL, no server.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/protocol/Tests.cmake)
    include(protocol/Tests.cmake)
endif()

# The evaluation harness end to end on a tiny scene (GL, llvmpipe).
add_test(NAME EvalHarnessGLTest.TinySceneEndToEnd
    COMMAND ${CMAKE_COMMAND} -DEVAL=$<TARGET_FILE:obscura-eval>
            -DSCENE=${CMAKE_SOURCE_DIR}/tests/scenes/tiny.json
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/eval-smoke
            -P ${CMAKE_CURRENT_SOURCE_DIR}/eval/CheckEvalOutput.cmake)
set_tests_properties(EvalHarnessGLTest.TinySceneEndToEnd PROPERTIES TIMEOUT 300)
# obscura-render --slice end to end (CPU only).
add_test(NAME RenderSliceTest.WritesObliqueSlab
    COMMAND ${CMAKE_COMMAND} -DRENDER=$<TARGET_FILE:obscura-render>
            -DVOLUME=${OBSCURA_DATA_DIR}/CT_pitch.nii.gz
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/slice-render
            -P ${CMAKE_CURRENT_SOURCE_DIR}/render/CheckSliceRender.cmake)
set_tests_properties(RenderSliceTest.WritesObliqueSlab PROPERTIES TIMEOUT 120)
# obscura-genvolume and obscura-pyramid end to end (CPU only).
add_test(NAME PyramidToolsTest.GeneratesConvertsAndVerifies
    COMMAND ${CMAKE_COMMAND} -DGENVOLUME=$<TARGET_FILE:obscura-genvolume>
            -DPYRAMID=$<TARGET_FILE:obscura-pyramid>
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/pyramid-tools
            -P ${CMAKE_CURRENT_SOURCE_DIR}/bricks/CheckPyramidTools.cmake)
set_tests_properties(PyramidToolsTest.GeneratesConvertsAndVerifies PROPERTIES TIMEOUT 120)
include(server/Tests.cmake)
include(pacs/Tests.cmake)
include(native/Tests.cmake)
include(web/Tests.cmake)
# The link estimate and adaptation across shaped links (network namespaces,
# tc tbf, nftables loss, a delay relay; needs root: skipped otherwise).
add_test(NAME ShapedLinkTest.EstimatesAndAdaptsToTheLink
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/net/shaped_link_test.sh
            $<TARGET_FILE:obscura-server> $<TARGET_FILE:obscura-cli>)
set_tests_properties(ShapedLinkTest.EstimatesAndAdaptsToTheLink PROPERTIES
    TIMEOUT 400 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
