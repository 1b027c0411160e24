target_sources(obscura_server PRIVATE
    render/BrickGrid.cpp
    render/Camera.cpp
    render/FrameTarget.cpp
    render/GradientVolume.cpp
    render/Light.cpp
    render/MethodParameters.cpp
    render/RaycastPass.cpp
    render/RenderContext.cpp
    render/RenderMethod.cpp
    render/Renderer.cpp
    render/Scene.cpp
    render/StructureCache.cpp
    render/TransferFunction.cpp
    render/TransferFunctionTexture.cpp
    render/VolumeTexture.cpp
    render/LabelTexture.cpp
    render/methods/EmissionAbsorptionMethod.cpp
    render/methods/PhongMethod.cpp
    render/methods/ReferenceAoMethod.cpp
    render/methods/ReferenceLightMethod.cpp
    render/methods/Dsat3dMethod.cpp
    render/methods/VomMethod.cpp
    render/methods/LightVolumeMethod.cpp
    render/lighting/IlluminationVolume.cpp
    render/lighting/MdosKernel.cpp
    render/methods/SliceMethod.cpp
    render/methods/VaoMethod.cpp
    render/methods/VctMethod.cpp
    render/methods/LhistMethod.cpp
    render/lhist/LhistTable.cpp
    render/ao/AoScreenBuffers.cpp
    render/ao/BilateralBlur.cpp
    render/ao/OpacityVolume.cpp
    render/ao/VolumeAoPass.cpp
    render/ao/MeshVoxeliser.cpp
    render/ao/TriangleMesh.cpp
    render/sat/DensitySat.cpp
    render/sat/DensitySatCpu.cpp
    render/sat/ScreenSat.cpp
    render/reference/ExtinctionTable.cpp
    render/reference/ProgressiveAccumulator.cpp
    render/reference/ReferencePass.cpp
    render/lhist/ClusteredHistograms.cpp
    render/lhist/HistogramPacking.cpp
    render/lhist/LhistCache.cpp
    render/lhist/LhistPreprocess.cpp
    render/lhist/LhistStore.cpp
    render/lhist/LocalHistograms.cpp
    render/lhist/VectorQuantiser.cpp
)
target_include_directories(obscura_server PRIVATE ${CMAKE_SOURCE_DIR}/shaders)

set(OBSCURA_SHADER_FILES
    common_bindings.glsl
    common_ray.glsl
    common_shading.glsl
    fullscreen.vert
    gradient_build.comp
    raycast.frag
    reference_ao.frag
    reference_common.glsl
    reference_light.frag
    dsat3d_occlusion.glsl
    sat_box_query.comp
    sat_lookup.glsl
    sat_scan_columns.comp
    sat_scan_rows.comp
    vom_depth.glsl
    vom_shade.frag
    lightvol_propagate.comp
    lightvol_blend.comp
    lightvol_shade.glsl
    slice_step.frag
    slice_final.frag
    vao_ao.glsl
    opacity_volume.comp
    bilateral_blur.comp
    vao_composite.comp
    mesh_voxelise.comp
    lhist_shade.glsl
)
obscura_embed_files(TARGET obscura_server NAME embeddedShaders
    BASE_DIR ${CMAKE_SOURCE_DIR}/shaders FILES ${OBSCURA_SHADER_FILES})
obscura_embed_files(TARGET obscura_server NAME embeddedPresets
    BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/render/presets
    FILES ct-bone.json ct-soft-tissue.json generic.json mri-brain.json cornell.json)
