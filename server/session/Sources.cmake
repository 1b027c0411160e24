# The service (sessions, render thread, encoders) and the server that wires
# it to the network layer: its own library so the render core stays free of
# Boost and libjpeg.
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
add_library(obscura_server STATIC)
target_include_directories(obscura_server PUBLIC include PRIVATE .)
target_link_libraries(obscura_server PUBLIC obscura_net obscura_render
    PRIVATE obscura_warnings PkgConfig::TURBOJPEG obscura::oiio)
target_sources(obscura_server PRIVATE
    session/BrickedDatasets.cpp
    session/DatasetCatalog.cpp
    session/DatasetHandlers.cpp
    session/FrameScheduler.cpp
    session/LinkAdaptation.cpp
    session/LinkEstimator.cpp
    session/MethodBands.cpp
    session/AnnotationHandlers.cpp
    session/MeasureHandlers.cpp
    session/OverlayHandlers.cpp
    session/PacsHandlers.cpp
    session/PyramidHandlers.cpp
    session/PickRay.cpp
    session/PresetHandlers.cpp
    session/ProtocolMapping.cpp
    session/RandomToken.cpp
    session/RenderService.cpp
    session/Server.cpp
    session/Session.cpp
    session/SessionAdmission.cpp
    session/SessionFrames.cpp
    session/SessionHandlers.cpp
    session/SessionTimings.cpp
    session/ShareHandlers.cpp
    session/SlicePlanner.cpp
    session/StillAccumulation.cpp
    session/ShareRegistry.cpp
    session/SliceFrame.cpp
    session/SliceViewSet.cpp
    session/StateHandlers.cpp
    session/UploadHandlers.cpp
    session/VideoHandlers.cpp
    session/ViewHandlers.cpp
)
