// `lightvol` shading at every ray-cast sample (ropinski2010 section 5,
// docs/methods/lightvol.md), empty unless SHADING_LIGHTVOL:
//   q = t(x) * (ambient + E * c(x) * T(x)) + |grad|-fade * c_s * E * T(x)
// with t the TF colour, c the propagated chromaticity, T the transmittance
// to the light from the illumination volume, E the light colour * intensity
// and c_s the Blinn-Phong specular term. Uses common_shading.glsl's
// uniforms (light direction, specular, shininess, gradient fade).
#ifdef SHADING_LIGHTVOL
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

float gLightvolJitter = -1.0;  // this pixel's shift in [0,1), hashed once

vec3 lightvolLookup(vec3 p) {
    if (gLightvolJitter < 0.0)
        gLightvolJitter =
            fract(jitter01(uvec2(gl_FragCoord.yx) + 7919u, uFrameIndex) + uPassOffset);
    return p + uLightvolOffset + (gLightvolJitter - 0.5) * uLightvolJitter;
}

// uLightvolCubic = 1: cubic B-spline reconstruction of the illumination
// from 8 trilinear fetches (Sigg and Hadwiger, "Fast third-order texture
// filtering", GPU Gems 2, ch. 20, 2005). The trilinear lookup is only C0:
// its kinks at every cell face show on surfaces as the cell lattice; the
// B-spline is C2 (and smooths the shadow by about one cell).
uniform int uLightvolCubic;

vec4 lightvolFetch(vec3 p) {
    if (uLightvolCubic == 0) return texture(uLightVolume, p);
    vec3 size = vec3(textureSize(uLightVolume, 0));
    vec3 x = p * size - 0.5;
    vec3 i = floor(x);
    vec3 f = x - i;
    vec3 w0 = (1.0 / 6.0) * (1.0 - f) * (1.0 - f) * (1.0 - f);
    vec3 w1 = (2.0 / 3.0) - 0.5 * f * f * (2.0 - f);
    vec3 w2 = (2.0 / 3.0) - 0.5 * (1.0 - f) * (1.0 - f) * (1.0 + f);
    vec3 w3 = (1.0 / 6.0) * f * f * f;
    vec3 g0 = w0 + w1;  // weight of the fetch between cells i-1 and i
    vec3 g1 = w2 + w3;  // ... between i+1 and i+2
    vec3 a = (i - 0.5 + w1 / g0) / size;  // texel centres: (index + 0.5) / size
    vec3 b = (i + 1.5 + w3 / g1) / size;
    vec4 s000 = texture(uLightVolume, vec3(a.x, a.y, a.z));
    vec4 s100 = texture(uLightVolume, vec3(b.x, a.y, a.z));
    vec4 s010 = texture(uLightVolume, vec3(a.x, b.y, a.z));
    vec4 s110 = texture(uLightVolume, vec3(b.x, b.y, a.z));
    vec4 s001 = texture(uLightVolume, vec3(a.x, a.y, b.z));
    vec4 s101 = texture(uLightVolume, vec3(b.x, a.y, b.z));
    vec4 s011 = texture(uLightVolume, vec3(a.x, b.y, b.z));
    vec4 s111 = texture(uLightVolume, vec3(b.x, b.y, b.z));
    vec4 z0 = g0.y * (g0.x * s000 + g1.x * s100) + g1.y * (g0.x * s010 + g1.x * s110);
    vec4 z1 = g0.y * (g0.x * s001 + g1.x * s101) + g1.y * (g0.x * s011 + g1.x * s111);
    return g0.z * z0 + g1.z * z1;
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
