target_sources(obscura_render PRIVATE
    gpu/EglContext.cpp
    gpu/GlAllocation.cpp
    gpu/GlDebug.cpp
    gpu/GlProgram.cpp
    gpu/GpuTimer.cpp
    gpu/PixelReadback.cpp
    gpu/ShaderSource.cpp
)
