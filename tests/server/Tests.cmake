# Server tier: conformance tests against a real obscura-server child process
# on loopback (GL on llvmpipe, hence *GLTest). Each test is registered by
# name so ctest runs them one process (and one server) at a time.
add_executable(obscura_server_tests server/ServerGLTest.cpp server/PresetsGLTest.cpp
    server/ServerProcess.cpp)
target_link_libraries(obscura_server_tests PRIVATE obscura_client obscura_warnings GTest::gtest_main
    obscura::oiio OpenSSL::SSL OpenSSL::Crypto)
target_compile_definitions(obscura_server_tests PRIVATE
    OBSCURA_SERVER_BINARY="$<TARGET_FILE:obscura-server>"
    OBSCURA_DATA_DIR="${OBSCURA_DATA_DIR}")
add_dependencies(obscura_server_tests obscura-server)
foreach(test HandshakeWelcomesWithCapabilities FrameReflectsCameraSeqAndDecodes
        VersionMismatchIsRefused MessageBeforeHelloIsBadState
        MalformedJsonGivesErrorAndSessionWorks UnknownTypeGivesError
        BadNumbersGiveErrorsAndSessionWorks BadMethodParameterIsRefused
        BinaryGarbageClosesWithPolicyViolation EightConcurrentClientsEachGetFrames
        ClientVanishingMidFrameDoesNotHurtOthers SlowReaderGetsAtMostWindowFrames
        ScreenshotPngChecksumMatchesPixels ScreenshotsOfOneStateAreBitIdentical
        AnInteractiveFrameIsTheSamePixelsWhateverFramesCameBefore
        AnInteractiveFrameIsNearTheStillOfItsCamera
        StillInRawEncodingCarriesChecksum
        HealthMetricsAndStaticFiles)
    add_test(NAME ServerGLTest.${test}
        COMMAND obscura_server_tests --gtest_filter=ServerGLTest.${test})
    set_tests_properties(ServerGLTest.${test} PROPERTIES TIMEOUT 120)
endforeach()
# list_presets, dataset-default presets and the first-view demo.
foreach(test ListPresetsAnswersEveryPresetInSetTfShape DatasetOpenedNamesItsPresetAndItIsTheListedOne
        TheChestCtDemoLeadsTheCatalog)
    add_test(NAME PresetsGLTest.${test}
        COMMAND obscura_server_tests --gtest_filter=PresetsGLTest.${test})
    set_tests_properties(PresetsGLTest.${test} PROPERTIES TIMEOUT 120)
endforeach()
# Servers started with their own flags or config file.
foreach(test GracefulShutdownClosesSessionsWithReason ShutdownRightAfterStartExitsCleanly
        MaxFramesInFlightFromConfigReachesRenderThread ListDatasetsGivesRealDimsOfUnopenedFiles
        DatasetOpenedCarriesHistogram AuthTokenRequiredAndChecked
        AuthTokenFromEnvironmentAndNoTokenMeansNoAuth IdleSessionIsClosedWithIdleTimeout
        ConnectionBeyondMaxSessionsIsRefused UploadedVolumeIsListedOpenedAndRendered
        UploadWithWrongSha256IsRefused OversizedUploadIsTooLarge TlsServesHttpsAndWssWithFrames)
    add_test(NAME ServerGLTest.Config.${test}
        COMMAND obscura_server_tests --gtest_filter=ServerConfigGLTest.${test})
    set_tests_properties(ServerGLTest.Config.${test} PROPERTIES TIMEOUT 120)
endforeach()

# Session features (progressive streaming, pick, shared sessions) and
# obscura-cli against a real server; PickGLTest reads the demo phantom from
# obscura_render to check pick values.
add_executable(obscura_session_tests server/ProgressiveGLTest.cpp server/PickGLTest.cpp
    server/SharedSessionGLTest.cpp server/CliGLTest.cpp server/FairnessGLTest.cpp
    server/SliceGLTest.cpp server/ServerProcess.cpp)
target_link_libraries(obscura_session_tests PRIVATE obscura_client obscura_render obscura_warnings
    GTest::gtest_main obscura::oiio)
target_compile_definitions(obscura_session_tests PRIVATE
    OBSCURA_SERVER_BINARY="$<TARGET_FILE:obscura-server>"
    OBSCURA_CLI_BINARY="$<TARGET_FILE:obscura-cli>")
add_dependencies(obscura_session_tests obscura-server obscura-cli)
foreach(test ProgressiveWholeBatchGLTest.RefinesUntilConvergedThenRestartsOnCameraChange
        ProgressiveGLTest.ABatchDrawnInBandsIsSentOnceComplete
        ProgressiveGLTest.RefinementRespectsTheFlowControlWindow
        ProgressiveGLTest.AFineLightVolumeIsBuiltOverTheSessionsTurns
        ProgressiveGLTest.ALargeVolumesGradientIsBuiltOverTheSessionsTurns
        ProgressiveGLTest.LongRefinementDoesNotStarveAnotherSession
        ProgressiveGLTest.AnIdleStillIsRefinedIntoTheFrameOfItsPasses
        ProgressiveGLTest.AScreenshotIsTheStillItsRefinementReaches
        ProgressiveGLTest.ASlowLinkGetsTheFirstAndTheConvergedPassOfAStill
        PickGLTest.CentrePixelHitsTheSkullFrontAndCornerMisses
        PickGLTest.OutsideViewportOrWithoutDatasetIsRefused
        SharedSessionGLTest.ViewersWatchTheOwnerAndEndWithIt
        SharedSessionGLTest.UnknownSessionIsNotFound
        CliGLTest.ScriptSavesDecodableFramesAndScreenshot
        CliGLTest.FailingCommandStopsTheScriptWithItsError
        CliGLTest.TfNamesTheServersPresets
        CliGLTest.BenchPrintsLatencyFigures
        CliGLTest.BenchWithANeighbourEndsWithTheFairnessLine
        CliGLTest.BenchRefusesTooManyNeighboursAndBadHeavyValues
        FairnessGLTest.LightClientIsServedBetweenHeavySlices
        FairnessCapGLTest.PixelSampleCapHoldsASessionToItsRate
        SliceGLTest.LongScreenshotIsDrawnInBoundedSlicesWithTheSamePixels
        SliceGLTest.LongMdosScreenshotIsDrawnInBoundedSweepRangesWithTheSamePixels
        SliceGLTest.AScreenshotAskedDuringASlicedFinalFrameIsAnswered
        SliceGLTest.ReferenceBandsKeepToTheSliceBudget)
    add_test(NAME ${test} COMMAND obscura_session_tests --gtest_filter=${test})
    set_tests_properties(${test} PROPERTIES TIMEOUT 120)
endforeach()

# H.264 frames over the protocol (PROTOCOL.md 5.1), decoded by the client library.
add_executable(obscura_video_session_tests server/VideoSessionGLTest.cpp server/ServerProcess.cpp)
target_link_libraries(obscura_video_session_tests PRIVATE obscura_client obscura_warnings
    GTest::gtest_main)
target_compile_definitions(obscura_video_session_tests PRIVATE
    OBSCURA_SERVER_BINARY="$<TARGET_FILE:obscura-server>")
add_dependencies(obscura_video_session_tests obscura-server)
foreach(test AClientThatDecodesH264GetsAKeyframeFirstThenADecodableStream
        TheIdleStillIsLosslessPng RequestKeyframeMakesTheNextFrameAnIdr
        AClientThatDidNotListH264IsRefusedIt AViewerJoiningMidStreamStartsAtAKeyframe
        AViewerWithoutH264GetsJpegCopiesOfTheOwnersVideo
        ConfigKeyframeIntervalAndEncoderReachTheSessionsStream)
    add_test(NAME VideoSessionGLTest.${test}
        COMMAND obscura_video_session_tests --gtest_filter=VideoSessionGLTest.${test})
    set_tests_properties(VideoSessionGLTest.${test} PROPERTIES TIMEOUT 120)
endforeach()

# vom structure selection with a label volume over the protocol.
add_executable(obscura_vom_labels_session_tests server/VomLabelsSessionGLTest.cpp
    server/ServerProcess.cpp)
target_link_libraries(obscura_vom_labels_session_tests PRIVATE obscura_client obscura_warnings
    GTest::gtest_main)
target_compile_definitions(obscura_vom_labels_session_tests PRIVATE
    OBSCURA_SERVER_BINARY="$<TARGET_FILE:obscura-server>")
add_dependencies(obscura_vom_labels_session_tests obscura-server)
add_test(NAME VomLabelsSessionGLTest.LabelsSelectAStructureAndBadLabelsAreRefused
    COMMAND obscura_vom_labels_session_tests
        --gtest_filter=VomLabelsSessionGLTest.LabelsSelectAStructureAndBadLabelsAreRefused)
set_tests_properties(VomLabelsSessionGLTest.LabelsSelectAStructureAndBadLabelsAreRefused
    PROPERTIES TIMEOUT 180)

# The lhist method's background preprocessing: progress, cache reuse, cancel.
add_executable(obscura_lhist_session_tests server/LhistSessionGLTest.cpp server/ServerProcess.cpp)
target_link_libraries(obscura_lhist_session_tests PRIVATE obscura_client obscura_warnings
    GTest::gtest_main)
target_compile_definitions(obscura_lhist_session_tests PRIVATE
    OBSCURA_SERVER_BINARY="$<TARGET_FILE:obscura-server>")
add_dependencies(obscura_lhist_session_tests obscura-server)
foreach(test ProgressThenFinalFrameThenCacheReusedAcrossSessionsAndRestart
        CancelTaskStopsThePreprocessingAndTheSessionCarriesOn
        ClientVanishingMidPreprocessingHurtsNothing
        ViewersGetTheOwnersProgressEvenWithAFullWindow
        AViewerCannotCancelAndLearnsOfTheOwnersCancel
        ACancelEndsOnlyThatSessionsWaitAndTheKeyStartsAgain
        ASessionThatLeavesMidPreprocessingLeavesNoJobRunning
        AFullJobQueueRefusesWithTooLargeUntilThereIsRoom)
    add_test(NAME LhistSessionGLTest.${test}
        COMMAND obscura_lhist_session_tests --gtest_filter=LhistSessionGLTest.${test})
    set_tests_properties(LhistSessionGLTest.${test} PROPERTIES TIMEOUT 180)
endforeach()

# Meshes over the protocol (docs/meshes.md), with a data directory of STL files.
add_executable(obscura_mesh_session_tests server/MeshSessionGLTest.cpp server/ServerProcess.cpp)
target_link_libraries(obscura_mesh_session_tests PRIVATE obscura_client obscura_warnings
    GTest::gtest_main)
target_compile_definitions(obscura_mesh_session_tests PRIVATE
    OBSCURA_SERVER_BINARY="$<TARGET_FILE:obscura-server>")
add_dependencies(obscura_mesh_session_tests obscura-server)
foreach(test DemoAndFileMeshesChangeTheFrameAndBadRequestsGetErrors
             MethodWithoutMeshSupportGetsAnErrorAndTheSessionGoesOn)
    add_test(NAME MeshSessionGLTest.${test}
        COMMAND obscura_mesh_session_tests --gtest_filter=MeshSessionGLTest.${test})
    set_tests_properties(MeshSessionGLTest.${test} PROPERTIES TIMEOUT 180)
endforeach()

# What a hostile client can do (docs/security.md): origins, share tokens,
# forged acks, non-reading sockets, pre-auth squatting, floods, slow HTTP,
# token files, upload quotas.
add_executable(obscura_hardening_tests server/HardeningGLTest.cpp server/RawConnection.cpp
    server/ServerProcess.cpp)
target_link_libraries(obscura_hardening_tests PRIVATE obscura_client obscura_warnings
    GTest::gtest_main OpenSSL::Crypto)
target_compile_definitions(obscura_hardening_tests PRIVATE
    OBSCURA_SERVER_BINARY="$<TARGET_FILE:obscura-server>")
add_dependencies(obscura_hardening_tests obscura-server)
foreach(test WebSocketFromAForeignPageIsRefused AllowedOriginsComeFromTheConfig
        SessionIdsAreRandomAndJoiningNeedsARevocableShareToken AckForAFrameNeverSentIsBadValue
        AClientThatAcksEverythingAndNeverReadsIsBoundedByTheSendQueue
        UnauthenticatedSocketsTakeNoSlotAndAreClosedAfterTheAuthTimeout
        RefusedInputDoesNotResetTheIdleTimer ConnectionsPerAddressAreCapped
        InvalidInputCountsAgainstTheRateLimitAndRepliesStaySmall
        HttpHeadSendsNoBodyAndSlowRequestsAreCutOff TokenFromAFileAndMetricsBehindIt
        UploadsArePrivateQuotaBoundAndGoWithTheirSession)
    add_test(NAME HardeningGLTest.${test}
        COMMAND obscura_hardening_tests --gtest_filter=HardeningGLTest.${test})
    set_tests_properties(HardeningGLTest.${test} PROPERTIES TIMEOUT 120)
endforeach()

# Hostile uploads (issue 15): detached data files, headers declaring more
# than the file holds, allocation failures; the server must keep serving.
add_executable(obscura_hostile_upload_tests server/HostileUploadGLTest.cpp server/ServerProcess.cpp)
target_link_libraries(obscura_hostile_upload_tests PRIVATE obscura_client obscura_warnings
    GTest::gtest_main OpenSSL::Crypto ZLIB::ZLIB)
target_compile_definitions(obscura_hostile_upload_tests PRIVATE
    OBSCURA_SERVER_BINARY="$<TARGET_FILE:obscura-server>")
add_dependencies(obscura_hostile_upload_tests obscura-server)
foreach(test DetachedDataFileIsBadValueAndLeaksNothing
        HugeDeclaredVolumesAreErrorsAndOthersKeepGettingFrames
        AllocationFailureIsAnErrorAndOthersKeepGettingFrames
        VolumeBudgetFromConfigIsAnnouncedAndApplied)
    add_test(NAME HostileUploadGLTest.${test}
        COMMAND obscura_hostile_upload_tests --gtest_filter=HostileUploadGLTest.${test})
    set_tests_properties(HostileUploadGLTest.${test} PROPERTIES TIMEOUT 180)
endforeach()
# Loops a client can stretch stay bounded (docs/security.md): a pick
# from the largest camera distance answers, and the server still stops.
add_executable(obscura_bounded_loops_tests server/BoundedLoopsGLTest.cpp server/ServerProcess.cpp)
target_link_libraries(obscura_bounded_loops_tests PRIVATE obscura_client obscura_warnings
    GTest::gtest_main)
target_compile_definitions(obscura_bounded_loops_tests PRIVATE
    OBSCURA_SERVER_BINARY="$<TARGET_FILE:obscura-server>")
add_dependencies(obscura_bounded_loops_tests obscura-server)
add_test(NAME BoundedLoopsGLTest.PickFromAHugeDistanceAnswersAndTheServerStillStops
    COMMAND obscura_bounded_loops_tests
        --gtest_filter=BoundedLoopsGLTest.PickFromAHugeDistanceAnswersAndTheServerStillStops)
set_tests_properties(BoundedLoopsGLTest.PickFromAHugeDistanceAnswersAndTheServerStillStops
    PROPERTIES TIMEOUT 120)

# Slice views, linked picking and measurements (issue 19, PROTOCOL.md 4.3):
# CT_pitch.nii.gz from the shared data and the demo phantom, against the MPR
# golden and the CPU renderer.
add_executable(obscura_slice_view_tests server/SliceViewGLTest.cpp server/ServerProcess.cpp
    support/GoldenImage.cpp)
target_link_libraries(obscura_slice_view_tests PRIVATE obscura_client obscura_render
    obscura_warnings GTest::gtest_main obscura::oiio)
target_include_directories(obscura_slice_view_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(obscura_slice_view_tests PRIVATE
    OBSCURA_SERVER_BINARY="$<TARGET_FILE:obscura-server>"
    OBSCURA_DATA_DIR="${OBSCURA_DATA_DIR}"
    OBSCURA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(obscura_slice_view_tests obscura-server)
foreach(test ViewsStreamTheirOwnFramesAndTheAxialMatchesTheGolden LinkedPickMovesTheOtherViews
        MeasurementsInPatientSpace HostileRequestsAreRefusedAndWorkStaysBounded)
    add_test(NAME SliceViewGLTest.${test}
        COMMAND obscura_slice_view_tests --gtest_filter=SliceViewGLTest.${test})
    set_tests_properties(SliceViewGLTest.${test} PROPERTIES TIMEOUT 180)
endforeach()

# A real Session on Beast's in-memory stream, failing at every operation in
# turn (issue 16): in process, with a RenderService on llvmpipe.
add_executable(obscura_session_stream_tests server/SessionStreamGLTest.cpp)
target_link_libraries(obscura_session_stream_tests PRIVATE obscura_server obscura_warnings
    GTest::gtest_main)
foreach(test ScriptCompletesOnAStreamThatNeverFails FailureAtEveryOperationEndsTheSessionCleanly
        FailureAtEveryWriteOfSplitFramesEndsTheSessionCleanly
        PeerVanishingMidWriteIsSurvived PeerVanishingMidFrameIsSurvived)
    add_test(NAME SessionStreamGLTest.${test}
        COMMAND obscura_session_stream_tests --gtest_filter=SessionStreamGLTest.${test})
    set_tests_properties(SessionStreamGLTest.${test} PROPERTIES TIMEOUT 600)
endforeach()

# Slice planes in the 3D view and annotated screenshots (issue 19,
# set_overlays and screenshot {annotate}, docs/mpr.md sections 10-11).
add_executable(obscura_overlay_tests server/SlicePlanesGLTest.cpp
    server/AnnotatedScreenshotGLTest.cpp server/ServerProcess.cpp)
target_link_libraries(obscura_overlay_tests PRIVATE obscura_client obscura_warnings
    GTest::gtest_main nlohmann_json::nlohmann_json obscura::oiio)
target_include_directories(obscura_overlay_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(obscura_overlay_tests PRIVATE
    OBSCURA_SERVER_BINARY="$<TARGET_FILE:obscura-server>"
    OBSCURA_DATA_DIR="${OBSCURA_DATA_DIR}")
add_dependencies(obscura_overlay_tests obscura-server)
foreach(test SlicePlanesGLTest.PlanesAreOffByDefaultAndFollowTheViews
        SlicePlanesGLTest.SlicedScreenshotHasThePixelsOfAWholeOne
        AnnotatedScreenshotGLTest.TheChecksummedStillIsUnchangedAndTheCopyDiffersAtTheEdges)
    add_test(NAME ${test} COMMAND obscura_overlay_tests --gtest_filter=${test})
    set_tests_properties(${test} PROPERTIES TIMEOUT 180)
endforeach()

# The link estimate in get_stats, over a real socket (issue 20; shaped links:
# tests/net/shaped_link_test.sh).
add_executable(obscura_link_stats_tests server/LinkStatsGLTest.cpp server/ServerProcess.cpp)
target_link_libraries(obscura_link_stats_tests PRIVATE obscura_client obscura_warnings
    GTest::gtest_main)
target_compile_definitions(obscura_link_stats_tests PRIVATE
    OBSCURA_SERVER_BINARY="$<TARGET_FILE:obscura-server>")
add_dependencies(obscura_link_stats_tests obscura-server)
add_test(NAME LinkStatsGLTest.GetStatsReportsTheLinkEstimateAndTheChoice
    COMMAND obscura_link_stats_tests
            --gtest_filter=LinkStatsGLTest.GetStatsReportsTheLinkEstimateAndTheChoice)
set_tests_properties(LinkStatsGLTest.GetStatsReportsTheLinkEstimateAndTheChoice PROPERTIES
    TIMEOUT 120)
add_test(NAME LinkStatsGLTest.ABusyClientsHeldTimeIsNotTakenForTheLink
    COMMAND obscura_link_stats_tests
            --gtest_filter=LinkStatsGLTest.ABusyClientsHeldTimeIsNotTakenForTheLink)
set_tests_properties(LinkStatsGLTest.ABusyClientsHeldTimeIsNotTakenForTheLink PROPERTIES
    TIMEOUT 120)

# Large datasets through the server (issue 17, docs/large-volumes.md): the
# header's geometry, the pyramid built as a background job with progress,
# shared, cancellable, and rebuilt when its cache file is damaged.
add_executable(obscura_bricked_server_tests server/BrickedServerGLTest.cpp server/ServerProcess.cpp)
target_link_libraries(obscura_bricked_server_tests PRIVATE obscura_client obscura_warnings
    GTest::gtest_main nlohmann_json::nlohmann_json OpenSSL::Crypto)
target_compile_definitions(obscura_bricked_server_tests PRIVATE
    OBSCURA_SERVER_BINARY="$<TARGET_FILE:obscura-server>")
add_dependencies(obscura_bricked_server_tests obscura-server)
foreach(test AnAnisotropicNrrdOpensBrickedWithTheBoxAndImageOfTheWholeLoad
        ABrickedStillIsRefinedOnceItsBricksAreIn
        ThePyramidBuildsInTheBackgroundWithProgressSharedAndCancellable
        AClientLeavingMidBuildStopsItAndOthersAreServed GetStatsAndMetricsReportTheBrickStream
        ADamagedCacheFileIsRebuiltWithAWarning ViewersOfASharedSessionGetTheOwnersPyramidProgress
        AnUploadAboveTheThresholdOpensBricked)
    add_test(NAME BrickedServerGLTest.${test}
        COMMAND obscura_bricked_server_tests --gtest_filter=BrickedServerGLTest.${test})
    set_tests_properties(BrickedServerGLTest.${test} PROPERTIES TIMEOUT 180)
endforeach()
