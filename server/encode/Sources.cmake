target_sources(obscura_server PRIVATE encode/EncoderPool.cpp encode/FrameEncoder.cpp)
