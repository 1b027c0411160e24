#version 450 core
// One view-aligned slice of the slice-based renderer of `slices`, `dos` and
// `mdos` (solteszova2010 after Schott 2009, docs/methods/mdos.md,
// docs/methods/mdos.md), drawn front to back with ping-pong targets:
//   occ   = sum_j w_j O_{i-1}(x + offset_j)      the elliptical (or circular) kernel
//   C_i   = C_{i-1} + (1 - A_{i-1}) a c (ambient + E (1 - occ))
//   A_i   = A_{i-1} + (1 - A_{i-1}) a
//   O_i   = occ + (1 - occ) a_L                  occlusion buffer for the next slice
// where the light term's a is the slab's opacity with the light's attenuation
// inside the slab (inSlabLight; the ambient term keeps a).
// a_L is the sample's opacity for the light's path between two slices,
// d / cos(tilt) long (the view ray's is d / cos of its own angle): without
// this a light 60 degrees off the view axis sees half the optical depth.
// Without occlusion (plain slicing) 1 - occ is 1. Where the kernel spans
// few pixels SliceMethod uploads it with neighbouring taps merged.
// uPaperModel: the paper's Eqs. 13-14 instead of the over operator:
//   l_i = 1 / (1 + occ)   (Eq. 13)      O_i = occ + a_L   (Eq. 14, unbounded)
// Each pixel samples its slice at a depth shifted by a per-pixel fraction
// of the slice distance (the same on every slice, stratified over the
// frame's passes): planes at one depth for all pixels cut surfaces in
// rings (moire); shifted per pixel they give noise the passes average.
#include "common_bindings.glsl"
#include "common_ray.glsl"
#include "common_bspline.glsl"

#define MAX_KERNEL_TAPS 81

layout(binding = BINDING_VOLUME) uniform sampler3D uVolume;
layout(binding = BINDING_TRANSFER_FUNCTION) uniform sampler1D uTransferFunction;
layout(binding = BINDING_SLICE_COLOR) uniform sampler2D uPreviousColor;
layout(binding = BINDING_SLICE_OCCLUSION) uniform sampler2D uPreviousOcclusion;

uniform float uSliceDepth;   // slice plane: this far from the eye along uForward, mm
uniform int uOcclusion;      // 0: plain slicing
uniform int uTapCount;
uniform float uLightPathScale;  // 1 / cos(tilt): light path between slices over d
uniform vec3 uTaps[MAX_KERNEL_TAPS];  // xy: offset in mm (right, up), z: weight
uniform float uPixelsPerMm;  // at this slice's depth
uniform float uValueScale;
uniform float uValueBias;
uniform float uTfSize;
uniform float uAmbient;
uniform vec3 uLightColor;
uniform int uPaperModel;       // 1: Eqs. 13-14, 0: 1 - occ and the over operator
uniform float uSliceJitter;    // per-pixel depth shift span, in slice distances (0 or 1)
uniform float uSliceSpacing;   // slice distance d, mm
uniform uint uFrameIndex;
uniform float uPassOffset;     // pass k of n: k/n

layout(location = 0) out vec4 outColor;
layout(location = 1) out vec4 outOcclusion;

vec4 transfer(float f) {
    float u = (clamp(f, 0.0, 1.0) * (uTfSize - 1.0) + 0.5) / uTfSize;
    return texture(uTransferFunction, u);
}

// The light scattered by the slab between two slices, over the light 1 - occ
// that reaches its front plane: the light is also attenuated inside the slab.
// A point at fraction t of the slab's depth lies behind t of the slab along
// the view ray (optical depth t tauView) and along the light (t tauLight),
// so for a slab of one material
//   int_0^1 tauView exp(-t (tauView + tauLight)) dt
//     = tauView / (tauView + tauLight) (1 - exp(-(tauView + tauLight))),
// with tau = -ln(transparency) x path scale. Taking it as the slab's opacity
// alone (the light at the front plane for the whole slab) overestimates lit
// surfaces by a first-order term in the slice distance: on CT bone at step
// 0.5 voxel and a light 70 degrees off the view axis, 15 % in display luma.
float inSlabLight(float transparency, float viewScale, float lightScale) {
    return viewScale / (viewScale + lightScale) *
           (1.0 - pow(transparency, viewScale + lightScale));
}

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec4 acc = texelFetch(uPreviousColor, pixel, 0);
    float occlusion = 0.0;
    if (uOcclusion != 0) {
        for (int j = 0; j < uTapCount; ++j) {
            vec2 at = (gl_FragCoord.xy + uTaps[j].xy * uPixelsPerMm) / uViewport;
            occlusion += uTaps[j].z * texture(uPreviousOcclusion, at).r;
        }
    }
    Ray ray = makeRay(gl_FragCoord.xy);
    // The slice plane along this pixel's ray; off-axis rays cross a longer
    // path between two planes, so their opacity is corrected by 1/cos.
    float cosine = max(dot(ray.worldDir, uForward), 1e-3);
    float shift = fract((uSliceJitter > 0.0 ? jitter01(uvec2(pixel), uFrameIndex) : 0.5) +
                        uPassOffset) - 0.5;
    float t = (uSliceDepth + shift * uSliceJitter * uSliceSpacing) / cosine;
    vec4 c = vec4(0.0);
    float lightAlpha = 0.0;
    float litAlpha = 0.0;  // the slab's scattering weight under the light, see inSlabLight
    if (t >= ray.tNear && t <= ray.tFar) {
        vec3 p = ray.origin + t * ray.direction;
        c = transfer(textureVolume(uVolume, p).r * uValueScale + uValueBias);
        float transparency = max(1.0 - c.a, 0.0);
        c.a = 1.0 - pow(transparency, 1.0 / cosine);
        lightAlpha = 1.0 - pow(transparency, uLightPathScale);
        litAlpha = c.a;
        if (uOcclusion != 0 && uPaperModel == 0)  // a uniform branch: no pow for plain slices
            litAlpha = inSlabLight(transparency, 1.0 / cosine, uLightPathScale);
    }
    float light = uPaperModel != 0 ? 1.0 / (1.0 + max(occlusion, 0.0))
                                   : 1.0 - clamp(occlusion, 0.0, 1.0);
    acc.rgb += (1.0 - acc.a) * c.rgb * (c.a * uAmbient + litAlpha * uLightColor * light);
    acc.a += (1.0 - acc.a) * c.a;
    outColor = acc;
    outOcclusion = vec4(uPaperModel != 0 ? occlusion + lightAlpha
                                         : occlusion + (1.0 - occlusion) * lightAlpha);
}
