target_sources(obscura_service PRIVATE encode/FrameEncoder.cpp)
