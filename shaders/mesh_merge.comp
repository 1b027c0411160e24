#version 450 core
// Merges one voxelised mesh into the opacity volume of vao/vct (docs/meshes.md):
// the mesh's coverage of a texel (occupied voxels / factor^3, the same box
// average as opacity_volume.comp) times its opacity m, composited with the
// TF opacity a already there: 1 - (1 - a)(1 - m), so a mesh inside
// material only adds to it.
#include "common_bindings.glsl"

layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

layout(binding = BINDING_MESH_OCCUPANCY) uniform usampler3D uOccupancy;
layout(binding = IMAGE_VAO_OUT, r16f) uniform image3D uOpacity;

uniform ivec3 uSourceDims;  // voxels of the occupancy grid (the scalar volume's)
uniform ivec3 uDims;        // opacity texels
uniform int uFactor;        // voxels per texel along each axis
uniform float uMeshOpacity;

void main() {
    ivec3 texel = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(texel, uDims))) return;
    uint covered = 0u;
    for (int z = 0; z < uFactor; ++z)
        for (int y = 0; y < uFactor; ++y)
            for (int x = 0; x < uFactor; ++x) {
                ivec3 voxel = texel * uFactor + ivec3(x, y, z);
                if (any(greaterThanEqual(voxel, uSourceDims))) continue;
                covered += texelFetch(uOccupancy, voxel, 0).r;
            }
    if (covered == 0u) return;
    float m = uMeshOpacity * float(covered) / float(uFactor * uFactor * uFactor);
    float a = imageLoad(uOpacity, texel).r;
    imageStore(uOpacity, texel, vec4(1.0 - (1.0 - a) * (1.0 - m)));
}
