
# The render core: GPU context, volumes, rendering; no sockets. Apps link it.
add_library(obscura_render STATIC)
target_include_directories(obscura_render PUBLIC include PRIVATE .)
target_link_libraries(obscura_render
    PUBLIC obscura_protocol glm::glm OpenGL::OpenGL OpenGL::EGL nlohmann_json::nlohmann_json
           spdlog::spdlog
    PRIVATE obscura_warnings ZLIB::ZLIB obscura::oiio obscura::tiff obscura::zstd
            ${DCMTK_LIBRARIES})
target_include_directories(obscura_render SYSTEM PRIVATE ${DCMTK_INCLUDE_DIRS})
target_compile_definitions(obscura_render PUBLIC GL_GLEXT_PROTOTYPES)

# Each area lists its own sources.
include(volume/Sources.cmake)
include(gpu/Sources.cmake)
include(render/Sources.cmake)
include(eval/Sources.cmake)

include(net/Sources.cmake)
include(session/Sources.cmake)
include(encode/Sources.cmake)
include(util/Sources.cmake)
include(bricks/Sources.cmake)
include(pacs/Sources.cmake)

add_subdirectory(app)
