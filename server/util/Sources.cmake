target_sources(obscura_server PRIVATE
    util/BackgroundJobs.cpp
    util/StructureCacheGauge.cpp
)
