target_sources(obscura_service PRIVATE
    session/DatasetCatalog.cpp
    session/FrameScheduler.cpp
    session/PacsHandlers.cpp
    session/PickRay.cpp
    session/PresetHandlers.cpp
    session/ProtocolMapping.cpp
    session/RandomToken.cpp
    session/RenderService.cpp
    session/SessionHandlers.cpp
    session/SessionTimings.cpp
    session/SlicePlanner.cpp
    session/ShareRegistry.cpp
    session/StateHandlers.cpp
    session/WebSocketSession.cpp
)
