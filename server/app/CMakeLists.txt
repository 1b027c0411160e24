
add_library(obscura_app_support STATIC SceneOptions.cpp SliceOptions.cpp ImageWriter.cpp
    GlSession.cpp)
target_include_directories(obscura_app_support PUBLIC .)
target_link_libraries(obscura_app_support PUBLIC obscura_render CLI11::CLI11
    PRIVATE obscura_warnings obscura::oiio)

add_executable(obscura-render RenderMain.cpp)
target_link_libraries(obscura-render PRIVATE obscura_app_support obscura_warnings)

add_executable(obscura-bench BenchMain.cpp)
target_link_libraries(obscura-bench PRIVATE obscura_app_support obscura_warnings)

# Large volumes: bricked against unbricked (docs/large-volumes.md).
add_executable(obscura-brickbench BrickBenchMain.cpp)
target_link_libraries(obscura-brickbench PRIVATE obscura_app_support obscura_warnings)

add_executable(obscura-eval EvalMain.cpp)
target_link_libraries(obscura-eval PRIVATE obscura_app_support obscura_warnings)
target_compile_definitions(obscura-eval PRIVATE OBSCURA_DEFAULT_DATA_DIR="${OBSCURA_DATA_DIR}")

add_executable(obscura-server ServerMain.cpp ServiceConfig.cpp)
target_link_libraries(obscura-server PRIVATE obscura_server CLI11::CLI11 obscura_warnings)
target_compile_definitions(obscura-server PRIVATE
    OBSCURA_DEFAULT_WEB_ROOT="${CMAKE_SOURCE_DIR}/client/web")

add_executable(obscura-lhist LhistPreprocessMain.cpp LhistEq2Benchmark.cpp)
target_link_libraries(obscura-lhist PRIVATE obscura_app_support obscura_warnings)
target_include_directories(obscura-lhist PRIVATE ${CMAKE_SOURCE_DIR}/server)

# Large volumes (docs/large-volumes.md): the synthetic generator and the
# streaming pyramid converter.
add_executable(obscura-genvolume GenVolumeMain.cpp)
target_link_libraries(obscura-genvolume PRIVATE obscura_render CLI11::CLI11 obscura_warnings)

add_executable(obscura-pyramid PyramidMain.cpp)
target_link_libraries(obscura-pyramid PRIVATE obscura_render CLI11::CLI11 obscura_warnings)
