# PACS (docs/pacs.md). CPU tier: the parsers of PACS answers and the config.
add_executable(obscura_pacs_tests pacs/PacsParsingTest.cpp)
target_link_libraries(obscura_pacs_tests PRIVATE obscura_pacs obscura_warnings GTest::gtest_main)
gtest_discover_tests(obscura_pacs_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

# Server tier: a real Orthanc (packages orthanc, orthanc-dicomweb) and a real
# obscura-server child; GL on llvmpipe, hence *GLTest. Exit 77 (skipped)
# without Orthanc. One process (one Orthanc, one server) per test.
add_executable(obscura_pacs_orthanc_tests pacs/PacsRoundTripGLTest.cpp pacs/OrthancProcess.cpp
    pacs/SyntheticCtSeries.cpp pacs/HostileDicomWeb.cpp server/ServerProcess.cpp)
target_link_libraries(obscura_pacs_orthanc_tests PRIVATE obscura_client obscura_warnings
    GTest::gtest glm::glm nlohmann_json::nlohmann_json ${DCMTK_LIBRARIES})
target_include_directories(obscura_pacs_orthanc_tests SYSTEM PRIVATE ${DCMTK_INCLUDE_DIRS})
target_compile_definitions(obscura_pacs_orthanc_tests PRIVATE
    OBSCURA_SERVER_BINARY="$<TARGET_FILE:obscura-server>")
add_dependencies(obscura_pacs_orthanc_tests obscura-server)
foreach(test PacsRoundTripGLTest.DicomWebSearchOpenRenderKeepsGeometryAndHounsfield
        PacsRoundTripGLTest.DimseFindAndGetKeepGeometryAndHounsfield
        PacsRoundTripGLTest.UnknownNodeAndSeriesAreNotFound
        PacsRoundTripGLTest.ASeriesOverTheBrickingThresholdOpensBricked
        HostilePacsGLTest.CancelStopsARetrievalAndLeavesNothingBehind
        HostilePacsGLTest.MalformedAndOversizedAnswersGiveClearErrors)
    add_test(NAME ${test} COMMAND obscura_pacs_orthanc_tests --gtest_filter=${test})
    set_tests_properties(${test} PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77 LABELS "pacs")
endforeach()
