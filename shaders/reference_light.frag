#version 450 core
// `reference-light`: single scattering with shadow rays to the light
// (docs/methods/evaluation.md, docs/RENDERING.md "Reference renderers"):
//   L = sum_i (1 - A_i) a_i c_i E T_light(x_i) + ambient * C + (1 - A) bg,
// E = light colour * intensity, T_light the transmittance from x_i to the
// light through the TF-applied volume (reference_common.glsl), C the
// emission-absorption composite. Isotropic phase with the albedo folded
// into c_i, no distance fall-off (as the baselines). The sum over samples
// is estimated per batch from K opacity-stratified sample points (see
// marchPrimary), one shadow ray each.
#include "common_bindings.glsl"
#include "common_ray.glsl"
#include "reference_common.glsl"

uniform int uPointLight;    // 1: point light at uLightPosition
uniform vec3 uToLight;      // directional / headlight: unit, towards the light (local frame)
uniform vec3 uLightPosition;  // local frame, mm
uniform vec3 uLightColor;   // colour * intensity
uniform float uShadowStep;  // quadrature step of the shadow rays, mm
uniform float uAmbient;

out vec4 fragColor;

vec3 gScatterSum = vec3(0.0);

bool onTarget(int j, vec3 p, vec3 rgb, inout uint rng) {
    vec3 w = uToLight;
    float lightDistance = 1e30;
    if (uPointLight != 0) {
        vec3 toLight = uLightPosition - (p - 0.5) * uBoxSize;
        lightDistance = length(toLight);
        w = toLight / max(lightDistance, 1e-6);
    }
    vec3 dirTex = w / uBoxSize;
    float len = min(exitDistance(p, dirTex), lightDistance);
    gScatterSum += rgb * transmittance(p, dirTex, len, uShadowStep, rand01(rng));
    return false;
}

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    if (!accumulating(pixel)) discard;  // ReferencePass scissors to the band
    uint rng = rngSeed(uvec2(pixel), uBatch, uSeed);
    Ray ray = makeRay(gl_FragCoord.xy);
    Composite c = marchPrimary(ray, uSamplesPerBatch, true, 0.0, rng);
    vec3 radiance = uLightColor * gScatterSum / float(uSamplesPerBatch) + uAmbient * c.rgb +
                    (1.0 - c.alpha) * uBackground.rgb;
    float alpha = 1.0 - (1.0 - c.alpha) * (1.0 - uBackground.a);
    fragColor = accumulate(pixel, vec4(radiance, alpha));
}
