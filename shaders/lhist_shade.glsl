// `lhist` shading (ropinski2008 section 4, docs/methods/lhist.md),
// included by raycast.frag; empty unless SHADING_LHIST. Uses the phong
// uniforms of common_shading.glsl (light, ambient, diffuse, specular,
// shininess, and uFadeLow/uFadeHigh as the homogeneous-region threshold).
//
// Per voxel the cluster-id volume holds two ids: r = forward hemisphere
// (the side the gradient of f points into: inside a bright object), g =
// backward (the open side in front of its surface). Row 0 of the table
// holds (E_env.rgb, O_env) per cluster, row 1 the glow (G.rgb, G); see
// server/render/lhist/LhistTable.h.
//
// Hemispheres: at surfaces (|grad f| above uFadeHigh) the open one alone,
// as reference-ao's hemisphere about the outward normal; in homogeneous
// regions (below uFadeLow, where the split plane is noise) both, averaged,
// with the Henyey-Greenstein phase of light against view scaling their
// light (section 4.1); smoothstep between.
#ifdef SHADING_LHIST
#ifdef LHIST_ENVIRONMENT_VOLUMES
// reference-bleed: per-voxel entries gathered directly, no ids or table.
#include "reference_bleed_environment.glsl"
#else
layout(binding = BINDING_LHIST_IDS) uniform usampler3D uLhistIds;
layout(binding = BINDING_LHIST_TABLE) uniform sampler2D uLhistTable;
#endif
uniform ivec3 uLhistDims;
uniform float uLhistOcclusion;   // k: O_env scale
uniform float uLhistBleeding;    // scale of O_env as the hue interpolant
uniform float uLhistPhaseG;      // Henyey-Greenstein anisotropy
uniform float uLhistGlowGain;    // 1 - 1/h_max: glow opacity per unit of G
uniform float uLhistStepRatio;   // ray step / reference step, for the glow's opacity
uniform float uLhistOffset;      // isosurface mode: voxels along the outward normal to look up at

struct LhistEnvironment {
    vec4 forward;  // row 0 of the forward id: (E_env, O_env)
    vec4 backward;
#ifdef LHIST_GLOW
    vec4 glowForward;  // row 1: (G.rgb, G)
    vec4 glowBackward;
#endif
};

void lhistAccumulate(inout LhistEnvironment env, ivec3 voxel, float weight) {
    voxel = clamp(voxel, ivec3(0), uLhistDims - 1);
#ifdef LHIST_ENVIRONMENT_VOLUMES
    env.forward += weight * referenceBleedForward(voxel);
    env.backward += weight * referenceBleedBackward(voxel);
#else
    uvec2 ids = texelFetch(uLhistIds, voxel, 0).rg;
    env.forward += weight * texelFetch(uLhistTable, ivec2(int(ids.r), 0), 0);
    env.backward += weight * texelFetch(uLhistTable, ivec2(int(ids.g), 0), 0);
#endif
#ifdef LHIST_GLOW
    env.glowForward += weight * texelFetch(uLhistTable, ivec2(int(ids.r), 1), 0);
    env.glowBackward += weight * texelFetch(uLhistTable, ivec2(int(ids.g), 1), 0);
#endif
}

// Table entries at p (texture space): the nearest voxel's (the paper's two
// fetches), or with LHIST_TRILINEAR trilinear weights over the 8 voxels
// around p. Ids are not interpolable, their entries are: blending the
// entries removes the voxel-sized steps nearest ids leave on a surface.
// A define, not a uniform: llvmpipe runs both sides of a branch on a
// uniform condition, which made every nearest sample pay for the 8.
LhistEnvironment lhistEnvironment(vec3 p) {
    LhistEnvironment env;
    env.forward = vec4(0.0);
    env.backward = vec4(0.0);
#ifdef LHIST_GLOW
    env.glowForward = vec4(0.0);
    env.glowBackward = vec4(0.0);
#endif
    vec3 x = p * vec3(uLhistDims);
#ifndef LHIST_TRILINEAR
    lhistAccumulate(env, ivec3(floor(x)), 1.0);
#else
    vec3 lo = floor(x - 0.5);
    vec3 w = x - 0.5 - lo;
    ivec3 b = ivec3(lo);
    lhistAccumulate(env, b + ivec3(0, 0, 0), (1.0 - w.x) * (1.0 - w.y) * (1.0 - w.z));
    lhistAccumulate(env, b + ivec3(1, 0, 0), w.x * (1.0 - w.y) * (1.0 - w.z));
    lhistAccumulate(env, b + ivec3(0, 1, 0), (1.0 - w.x) * w.y * (1.0 - w.z));
    lhistAccumulate(env, b + ivec3(1, 1, 0), w.x * w.y * (1.0 - w.z));
    lhistAccumulate(env, b + ivec3(0, 0, 1), (1.0 - w.x) * (1.0 - w.y) * w.z);
    lhistAccumulate(env, b + ivec3(1, 0, 1), w.x * (1.0 - w.y) * w.z);
    lhistAccumulate(env, b + ivec3(0, 1, 1), (1.0 - w.x) * w.y * w.z);
    lhistAccumulate(env, b + ivec3(1, 1, 1), w.x * w.y * w.z);
#endif
    return env;
}

// The open hemisphere at a surface, both averaged where homogeneous.
vec4 lhistHemispheres(vec4 forward, vec4 backward, float surface) {
    return mix(0.5 * (forward + backward), backward, surface);
}

// Henyey-Greenstein phase of light travelling along -uLightDir scattered
// towards the viewer, relative to the isotropic 1/(4 pi).
float lhistPhase(vec3 viewDir) {
    float g = uLhistPhaseG;
    float cosTheta = dot(-uLightDir, viewDir);
    return (1.0 - g * g) / pow(max(1.0 + g * g - 2.0 * g * cosTheta, 1e-4), 1.5);
}

#ifdef LHIST_ISOSURFACE
// Isosurface mode shades the first hit only (lhistShadeHit); samples
// composite their unshaded TF colour.
vec4 lhistSample(vec4 c, vec3 gradientIndex, vec3 p, vec3 viewDir) {
    return c;
}

// Eq. 6 at the first hit: the ambient term I_a = 1 - k O_env (Col_iso
// white: the composite already carries the iso colour) plus Lambert and
// Blinn-Phong specular from the gradient; without a gradient the diffuse
// term takes I_a too. `rgb` is the premultiplied composite, `alpha` its opacity.
// The entries are looked up uLhistOffset voxels out along the outward
// normal (0: at the hit, the paper): the hit lies inside the surface layer,
// whose own voxels fill half its open hemisphere's plane.
vec3 lhistShadeHit(vec3 rgb, float alpha, vec3 p, vec3 viewDir) {
    vec3 gradientIndex = volumeGradient(p);
    vec3 g = gradientIndex * uInvRelSpacing;
    float magnitude = length(g);
    vec3 n = -g / max(magnitude, 1e-8);
    vec3 outwardIndex = -gradientIndex / max(length(gradientIndex), 1e-8);
    n = dot(n, viewDir) < 0.0 ? -n : n;
    float surface = smoothstep(uFadeLow, uFadeHigh, magnitude);
    vec3 q = p + surface * uLhistOffset * outwardIndex / vec3(uLhistDims);
    LhistEnvironment env = lhistEnvironment(q);
    float occlusion =
        clamp(uLhistOcclusion * lhistHemispheres(env.forward, env.backward, surface).a, 0.0, 1.0);
    float ambient = 1.0 - occlusion;
    float diffuse = mix(ambient, max(dot(n, uLightDir), 0.0), surface);
    vec3 h = normalize(uLightDir + viewDir);
    float specular = pow(max(dot(n, h), 0.0), uShininess) * surface;
    return (rgb * (uAmbient * ambient + uDiffuse * diffuse) + uSpecular * specular * alpha) *
           uLightColor;
}
#else
// DVR mode at every sample (section 4.3): in YUV the hue comes from
// lerp(tau_rgb, E_env / O_env, O_env) and the luminance is scaled by
// min(1 - O_env, Lambert); YUV is linear in RGB, so scaling Y and UV alike
// is the RGB product, and specular added to Y alone adds white.
// E_env / O_env is the environment's mean colour: E_env itself carries
// O_env once more and would darken the blend twice.
vec4 lhistSample(vec4 c, vec3 gradientIndex, vec3 p, vec3 viewDir) {
    vec3 g = gradientIndex * uInvRelSpacing;
    float magnitude = length(g);
    vec3 n = -g / max(magnitude, 1e-8);
    n = dot(n, viewDir) < 0.0 ? -n : n;
    float surface = smoothstep(uFadeLow, uFadeHigh, magnitude);
    LhistEnvironment env = lhistEnvironment(p);
    vec4 e = lhistHemispheres(env.forward, env.backward, surface);
    float occlusion = clamp(uLhistOcclusion * e.a, 0.0, 1.0);
    vec3 environmentColour = e.rgb / max(e.a, 1e-6);
    vec3 hue = mix(c.rgb, environmentColour, clamp(uLhistBleeding * e.a, 0.0, 1.0));
    float lambert = uAmbient + uDiffuse * max(dot(n, uLightDir), 0.0);
    float luminance =
        mix((1.0 - occlusion) * lhistPhase(viewDir), min(1.0 - occlusion, lambert), surface);
    vec3 h = normalize(uLightDir + viewDir);
    float specular = uSpecular * pow(max(dot(n, h), 0.0), uShininess) * surface;
    vec3 rgb = (hue * luminance + specular) * uLightColor;
#ifdef LHIST_GLOW
    // Section 4.4: a voxel the TF leaves transparent takes the normalised
    // glow G of its environment as opacity (per reference step) and the
    // glowing structures' mean colour, unlit: a halo around them.
    vec4 glow = lhistHemispheres(env.glowForward, env.glowBackward, surface);
    float transparent = 1.0 - step(1e-4, c.a);
    float glowAlpha =
        1.0 - pow(1.0 - clamp(uLhistGlowGain * glow.a, 0.0, 0.99), uLhistStepRatio);
    rgb = mix(rgb, glow.rgb / max(glow.a, 1e-6), transparent);
    c.a = mix(c.a, glowAlpha, transparent);
#endif
    return vec4(rgb, c.a);
}
#endif
#endif
