#version 450 core
// `lightvol`: the illumination volume the ray caster reads, at the
// luminance resolution, in RGBA8 (compact) or RGBA16F:
//   light passes: S = a0 * I0 + a1 * I1 over the propagations along the two
//     largest faces (ropinski2010 section 4.2; one face: a0 = 1), with the
//     transmittance from the luminance passes and the chromaticity from the
//     (possibly g_cs times coarser, trilinearly upsampled) chroma passes;
//   eye combine: rgb = (I.rgb + O.rgb) / 2, a = max(I.a, O.a) with O the
//     eye pass (paper: blend the chromaticities, the minimum of the
//     accumulated opacity).
#include "common_bindings.glsl"

layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

layout(binding = BINDING_LIGHTVOL_PREVIOUS) uniform sampler3D uLuminance0;  // I0 (eye: I)
layout(binding = BINDING_LIGHTVOL_SECOND) uniform sampler3D uLuminance1;    // I1 (eye: O)
layout(binding = BINDING_LIGHTVOL_CHROMA) uniform sampler3D uChroma0;
layout(binding = BINDING_LIGHTVOL_CHROMA_SECOND) uniform sampler3D uChroma1;
#ifdef LIGHTVOL_OUT_RGBA8
layout(binding = IMAGE_LIGHTVOL, rgba8) uniform writeonly image3D uOut;
#else
layout(binding = IMAGE_LIGHTVOL, rgba16f) uniform writeonly image3D uOut;
#endif

uniform ivec3 uDims;
uniform ivec3 uOutOffset;  // texel of cell 0 in uOut: 1 with the coefficients' apron
uniform int uFirstSlice;   // the dispatch covers slices z >= uFirstSlice (builds in steps)
uniform int uFaces;              // 1 or 2 propagations
uniform float uWeightPrincipal;  // a0; a1 = 1 - a0
uniform int uEyeCombine;
// 1: the luminance passes are twice as fine per axis (supersampled); a
// trilinear fetch at the cell's centre is the mean of its 2^3 fine cells.
uniform int uLuminanceAveraged;

float transmittanceAt(sampler3D luminance, ivec3 voxel, vec3 x) {
    if (uLuminanceAveraged != 0) return texture(luminance, x).a;
    return texelFetch(luminance, voxel, 0).a;
}

void main() {
    ivec3 voxel = ivec3(gl_GlobalInvocationID) + ivec3(0, 0, uFirstSlice);
    if (any(greaterThanEqual(voxel, uDims))) return;
    if (uEyeCombine != 0) {
        vec4 incoming = texelFetch(uLuminance0, voxel, 0);
        vec4 outgoing = texelFetch(uLuminance1, voxel, 0);
        imageStore(uOut, voxel + uOutOffset,
                   vec4(0.5 * (incoming.rgb + outgoing.rgb), max(incoming.a, outgoing.a)));
        return;
    }
    vec3 x = (vec3(voxel) + 0.5) / vec3(uDims);
    vec4 s = vec4(texture(uChroma0, x).rgb, transmittanceAt(uLuminance0, voxel, x));
    if (uFaces == 2) {
        vec4 second = vec4(texture(uChroma1, x).rgb, transmittanceAt(uLuminance1, voxel, x));
        s = mix(second, s, uWeightPrincipal);
    }
    imageStore(uOut, voxel + uOutOffset, s);
}
