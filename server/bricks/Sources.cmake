# Large volumes: the synthetic generator, the streaming pyramid converter,
# the pyramid file and the CPU brick cache (docs/large-volumes.md).
target_sources(obscura_render PRIVATE
    bricks/BrickCache.cpp
    bricks/MappedVolumeFile.cpp
    bricks/PyramidBuilder.cpp
    bricks/PyramidCache.cpp
    bricks/PyramidFile.cpp
    bricks/PyramidFormat.cpp
    bricks/SyntheticVolume.cpp
)
