target_sources(obscura_render PRIVATE
    util/BackgroundJobs.cpp
    util/StructureCacheGauge.cpp
)
