# Background jobs and the structure-cache gauge: no GL, no sockets. The core
# (obscura_render) and the network layer (obscura_net, for /metrics) link it,
# so the network layer needs nothing of the renderer.
find_package(Threads REQUIRED)
add_library(obscura_util STATIC util/BackgroundJobs.cpp util/BrickStreamStats.cpp
    util/StructureCacheGauge.cpp)
target_include_directories(obscura_util PUBLIC include)
target_link_libraries(obscura_util PUBLIC Threads::Threads PRIVATE obscura_warnings)
target_link_libraries(obscura_render PUBLIC obscura_util)
