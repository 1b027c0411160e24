target_sources(obscura_server PRIVATE encode/EncoderPool.cpp encode/FrameEncoder.cpp
    encode/VideoEncoder.cpp encode/VideoStream.cpp)
# H.264 through FFmpeg (libavcodec with libx264; NVENC when the GPU has it).
target_link_libraries(obscura_server PRIVATE obscura::libav)
