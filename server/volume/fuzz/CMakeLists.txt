# libFuzzer targets for every volume loader and the mesh parsers, configured
# standalone (cmake -S server/volume/fuzz) by run-fuzz.sh with clang: only the
# loader sources are compiled, instrumented, with ASan + UBSan.
cmake_minimum_required(VERSION 3.20)
project(obscura_loader_fuzz CXX C)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

get_filename_component(OBSCURA_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../../.. ABSOLUTE)
include(${OBSCURA_ROOT}/cmake/Dependencies.cmake)

set(VOLUME ${OBSCURA_ROOT}/server/volume)
add_library(obscura_loaders STATIC
    ${VOLUME}/Base64.cpp ${VOLUME}/ChestCtPhantom.cpp ${VOLUME}/DemoVolumes.cpp
    ${VOLUME}/StressVolumes.cpp
    ${VOLUME}/DicomLoader.cpp ${VOLUME}/Inflate.cpp ${VOLUME}/LoaderSupport.cpp
    ${VOLUME}/MetaImageLoader.cpp ${VOLUME}/NiftiLoader.cpp ${VOLUME}/NrrdLoader.cpp
    ${VOLUME}/RawLoader.cpp ${VOLUME}/TiffFile.cpp ${VOLUME}/TiffLoader.cpp ${VOLUME}/Volume.cpp
    ${VOLUME}/VolumeLoader.cpp ${VOLUME}/VoxelDecode.cpp ${VOLUME}/VtiLoader.cpp
    ${VOLUME}/VtkLoader.cpp ${VOLUME}/XmlScanner.cpp
    ${OBSCURA_ROOT}/server/render/ao/TriangleMesh.cpp)
target_include_directories(obscura_loaders PUBLIC ${OBSCURA_ROOT}/server
    ${OBSCURA_ROOT}/server/include ${OBSCURA_ROOT}/protocol/include)
target_include_directories(obscura_loaders SYSTEM PRIVATE ${DCMTK_INCLUDE_DIRS})
target_link_libraries(obscura_loaders PUBLIC glm::glm nlohmann_json::nlohmann_json
    spdlog::spdlog ZLIB::ZLIB obscura::oiio obscura::tiff ${DCMTK_LIBRARIES})
target_compile_options(obscura_loaders PRIVATE -fsanitize=fuzzer-no-link)

# One executable per format; FuzzLoader.cpp switches on OBSCURA_FUZZ_TARGET.
set(OBSCURA_FUZZ_TARGETS raw nrrd nifti metaimage dicom tiff vtk vti stl obj)
foreach(target ${OBSCURA_FUZZ_TARGETS})
    add_executable(fuzz_${target} FuzzLoader.cpp)
    target_compile_definitions(fuzz_${target} PRIVATE OBSCURA_FUZZ_TARGET="${target}")
    target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${target} PRIVATE obscura_loaders)
    set_target_properties(fuzz_${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endforeach()
