target_sources(obscura_service PRIVATE encode/EncoderPool.cpp encode/FrameEncoder.cpp)
