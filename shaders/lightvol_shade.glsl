// `lightvol` shading at every ray-cast sample (ropinski2010 section 5,
// docs/methods/lightvol.md), empty unless SHADING_LIGHTVOL:
//   q = t(x) * (ambient + E * c(x) * T(x)) + |grad|-fade * c_s * E * T(x)
// with t the TF colour, c the propagated chromaticity, T the transmittance
// to the light from the illumination volume, E the light colour * intensity
// and c_s the Blinn-Phong specular term. Uses common_shading.glsl's
// uniforms (light direction, specular, shininess, gradient fade).
#ifdef SHADING_LIGHTVOL
#include "common_bspline.glsl"
layout(binding = BINDING_LIGHTVOL) uniform sampler3D uLightVolume;
// Shift of the lookup towards the light (texture space, shadowBias cells):
// a surface sample between two illumination cells would otherwise pick up
// the attenuation of the cell inside the surface (coarse self-shadowing).
uniform vec3 uLightvolOffset;
// Span of the per-pixel lookup jitter along the light (texture space,
// lookupJitter cells), centred on the offset. The lattice of cells terraces
// a trilinear lookup on a surface (brightness follows the surface's
// position within its cell); a random shift per pixel, stratified over the
// frame's passes, turns the terraces into noise that the passes average.
uniform vec3 uLightvolJitter;
// The lookup's range per axis (texture space). Beyond the grid the texture's
// border is white, which is right only at faces the light enters through:
// there nothing outside absorbs. At the other faces the light has crossed
// the volume, so lookups stop at the last cell centre instead of blending
// towards white (a cut surface on the far side of the volume from the light
// glowed white where it lies in shadow).
uniform vec3 uLightvolClampLo;
uniform vec3 uLightvolClampHi;

float gLightvolJitter = -1.0;  // this pixel's shift in [0,1), hashed once

vec3 lightvolLookup(vec3 p) {
    if (gLightvolJitter < 0.0)
        gLightvolJitter =
            fract(jitter01(uvec2(gl_FragCoord.yx) + 7919u, uFrameIndex) + uPassOffset);
    vec3 q = p + uLightvolOffset + (gLightvolJitter - 0.5) * uLightvolJitter;
    return clamp(q, uLightvolClampLo, uLightvolClampHi);
}

// uLightvolCubic = 1: cubic B-spline reconstruction of the illumination
// (common_bspline.glsl). The trilinear lookup is only C0: its kinks at every
// cell face show on surfaces as the cell lattice; the B-spline is C2. Of the
// cells' values it smooths the shadow by about one cell; of prefiltered
// coefficients (lookupFilter interpolating, bspline_prefilter.comp) it
// passes through them, and may overshoot [0, 1] beside a sharp shadow edge:
// clamped, as transmittance and chromaticity are.
uniform int uLightvolCubic;
// Grid to texture coordinates: the coefficients' texture has an apron of one
// cell on every side (scale N / (N + 2), offset 1 / (N + 2)); else 1 and 0.
uniform vec3 uLightvolTexScale;
uniform vec3 uLightvolTexOffset;

vec4 lightvolFetch(vec3 p) {
    if (uLightvolCubic == 0) return texture(uLightVolume, p);
    vec3 t = p * uLightvolTexScale + uLightvolTexOffset;
    return clamp(textureBspline(uLightVolume, t), 0.0, 1.0);
}

vec3 lightvolShade(vec3 albedo, vec3 gradientIndex, vec3 p, vec3 viewDir) {
    vec4 illumination = lightvolFetch(lightvolLookup(p));
    float transmittance = illumination.a;
    vec3 g = gradientIndex * uInvRelSpacing;
    float magnitude = length(g);
    vec3 n = -g / max(magnitude, 1e-8);
    n = dot(n, viewDir) < 0.0 ? -n : n;
    vec3 h = normalize(uLightDir + viewDir);
    float specular =
        pow(max(dot(n, h), 0.0), uShininess) * smoothstep(uFadeLow, uFadeHigh, magnitude);
    return albedo * (uAmbient + uLightColor * illumination.rgb * transmittance) +
           uSpecular * specular * transmittance * uLightColor;
}

// specular = 0: the same without the gradient (the ray caster then reads the
// scalar volume, not the gradient volume: no normal is needed).
vec3 lightvolShadeDiffuse(vec3 albedo, vec3 p) {
    vec4 illumination = lightvolFetch(lightvolLookup(p));
    return albedo * (uAmbient + uLightColor * illumination.rgb * illumination.a);
}
#endif
