target_sources(obscura_service PRIVATE
    session/DatasetCatalog.cpp
    session/FrameScheduler.cpp
    session/MeasureHandlers.cpp
    session/PacsHandlers.cpp
    session/PickRay.cpp
    session/ProtocolMapping.cpp
    session/RandomToken.cpp
    session/RenderService.cpp
    session/SessionHandlers.cpp
    session/SessionTimings.cpp
    session/ShareRegistry.cpp
    session/SliceFrame.cpp
    session/SliceViewSet.cpp
    session/StateHandlers.cpp
    session/ViewHandlers.cpp
    session/WebSocketSession.cpp
)
