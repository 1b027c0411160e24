# The network layer (HTTP + WebSocket connections, connection caps, TLS): its
# own library, knowing nothing of sessions; the session layer below
# (obscura_server) links it, never the other way round, and it links nothing
# of the renderer (obscura_util holds the metrics' structure-cache gauge).
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
add_library(obscura_net STATIC)
target_include_directories(obscura_net PUBLIC include PRIVATE .)
target_link_libraries(obscura_net PUBLIC obscura_protocol obscura_util Boost::headers
    Threads::Threads OpenSSL::SSL OpenSSL::Crypto spdlog::spdlog
    PRIVATE obscura_warnings)
target_compile_definitions(obscura_net PUBLIC BOOST_ASIO_NO_DEPRECATED)
target_sources(obscura_net PRIVATE
    net/ConnectionLimiter.cpp
    net/HttpServer.cpp
    net/HttpSession.cpp
    net/OriginPolicy.cpp
    net/OutgoingQueue.cpp
    net/ServerMetrics.cpp
    net/UploadReceiver.cpp
    net/WebSocketConnection.cpp
)
