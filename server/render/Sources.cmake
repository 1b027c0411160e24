target_sources(obscura_render PRIVATE
    render/BackgroundServices.cpp
    render/BrickGrid.cpp
    render/Camera.cpp
    render/FrameTarget.cpp
    render/PassAccumulation.cpp
    render/PixelFootprint.cpp
    render/GradientBuild.cpp
    render/GradientVolume.cpp
    render/InterleavedResolve.cpp
    render/Light.cpp
    render/MethodParameters.cpp
    render/RaycastPass.cpp
    render/RayCounters.cpp
    render/GradientSource.cpp
    render/Reconstruction.cpp
    render/RenderContext.cpp
    render/RenderMethod.cpp
    render/Renderer.cpp
    render/Scene.cpp
    render/SampleCount.cpp
    render/StructureCache.cpp
    render/StructureKey.cpp
    render/CoreStructures.cpp
    render/TfPresetLibrary.cpp
    render/TransferFunction.cpp
    render/TransferFunctionTexture.cpp
    render/VolumeTexture.cpp
    render/LabelTexture.cpp
    render/bricks/BrickAddress.cpp
    render/bricks/BrickAtlas.cpp
    render/bricks/BrickCells.cpp
    render/bricks/BrickedRaycast.cpp
    render/bricks/BrickedVolume.cpp
    render/bricks/BrickFeedback.cpp
    render/bricks/BrickLoader.cpp
    render/bricks/BrickPageTable.cpp
    render/bricks/BrickPool.cpp
    render/bricks/BrickSlotLru.cpp
    render/methods/EmissionAbsorptionMethod.cpp
    render/methods/PhongMethod.cpp
    render/methods/ReferenceAoMethod.cpp
    render/methods/ReferenceLightMethod.cpp
    render/methods/Dsat3dMethod.cpp
    render/methods/VomMethod.cpp
    render/methods/LightVolumeMethod.cpp
    render/lighting/IlluminationBuild.cpp
    render/lighting/IlluminationVolume.cpp
    render/lighting/LightPropagation.cpp
    render/lighting/LightVolumeLevel.cpp
    render/lighting/MdosKernel.cpp
    render/methods/SliceMethod.cpp
    render/methods/VaoMethod.cpp
    render/methods/VctMethod.cpp
    render/methods/LhistMethod.cpp
    render/methods/LhistShading.cpp
    render/methods/ReferenceBleedMethod.cpp
    render/lhist/LhistTable.cpp
    render/ao/AoScreenBuffers.cpp
    render/ao/BilateralBlur.cpp
    render/ao/OpacityVolume.cpp
    render/ao/OpacityVolumeLevel.cpp
    render/ao/VolumeAoPass.cpp
    render/ao/MeshVoxeliser.cpp
    render/ao/TriangleMesh.cpp
    render/mesh/MeshRasterPass.cpp
    render/mesh/MeshSource.cpp
    render/overlay/PlaneOutlinePass.cpp
    render/annotate/BitmapFont.cpp
    render/annotate/ScreenshotAnnotation.cpp
    render/sat/DensitySat.cpp
    render/sat/DensitySatCpu.cpp
    render/sat/SatLevel.cpp
    render/sat/ScreenSat.cpp
    render/reference/ExtinctionTable.cpp
    render/reference/ProgressiveAccumulator.cpp
    render/reference/ReferencePass.cpp
    render/reference/BleedEnvironment.cpp
    render/lhist/ClusteredHistograms.cpp
    render/lhist/CodewordNeighbours.cpp
    render/lhist/HistogramPacking.cpp
    render/lhist/LhistAccess.cpp
    render/lhist/LhistCache.cpp
    render/lhist/LhistPreprocess.cpp
    render/lhist/LhistStore.cpp
    render/lhist/LocalHistograms.cpp
    render/lhist/LocalHistogramsGpu.cpp
    render/lhist/VectorQuantiser.cpp
    render/slice/LinkedViews.cpp
    render/slice/PlaneOutline.cpp
    render/slice/OrientationLabels.cpp
    render/slice/SliceRenderer.cpp
    render/slice/ViewPlane.cpp
    render/slice/VolumeSampler.cpp
    render/measure/Measurement.cpp
    render/measure/RegionStatistics.cpp
)
target_include_directories(obscura_render PRIVATE ${CMAKE_SOURCE_DIR}/shaders)

set(OBSCURA_SHADER_FILES
    common_bindings.glsl
    common_ray.glsl
    common_shading.glsl
    common_bspline.glsl
    volume_gradient.glsl
    fullscreen.vert
    gradient_build.comp
    raycast.frag
    reference_ao.frag
    reference_common.glsl
    reference_light.frag
    reference_display.frag
    dsat3d_occlusion.glsl
    sat_box_query.comp
    sat_lookup.glsl
    sat_scan_columns.comp
    sat_scan_rows.comp
    vom_depth.glsl
    vom_shade.frag
    lightvol_propagate.comp
    lightvol_blend.comp
    bspline_prefilter.comp
    lightvol_shade.glsl
    slice_step.frag
    slice_final.frag
    pass_resolve.frag
    vao_ao.glsl
    opacity_volume.comp
    bilateral_blur.comp
    vao_composite.comp
    mesh_voxelise.comp
    lhist_shade.glsl
    lhist_histograms.comp
    reference_bleed_environment.glsl
    mesh_merge.comp
    mesh_surface.vert
    mesh_surface.frag
    mesh_composite.glsl
    outline_quad.vert
    outline_occluded.frag
    bricked_page.glsl
    bricked_volume.glsl
)
obscura_embed_files(TARGET obscura_render NAME embeddedShaders
    BASE_DIR ${CMAKE_SOURCE_DIR}/shaders FILES ${OBSCURA_SHADER_FILES})
obscura_embed_files(TARGET obscura_render NAME embeddedPresets
    BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/render/presets
    FILES ct-skin-bone.json ct-bone.json ct-soft-tissue.json ct-lung.json mri-brain.json generic.json
        grey-ramp.json cornell.json)

# The interleaved resolve filters every interactive frame's bytes on the
# encoder's thread; GCC vectorises its loops at -O2 only when asked (0.5 ms
# instead of 3 ms for 1070x859 on this machine's cores).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    set_source_files_properties(render/InterleavedResolve.cpp
        PROPERTIES COMPILE_OPTIONS "-ftree-vectorize;-fvect-cost-model=dynamic")
endif()
