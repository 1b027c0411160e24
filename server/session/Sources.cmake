target_sources(obscura_service PRIVATE
    session/DatasetCatalog.cpp
    session/RenderService.cpp
    session/WebSocketSession.cpp
)
