#version 450 core
// A plane outline's fragment, seen through the volume in front of it
// (docs/mpr.md section 10). No method leaves a depth buffer (each keeps
// its own first-hit notion, some none), so the outline is not depth-tested
// against one: the fragment marches its own pixel's ray from where it
// enters the (clipped) volume up to the outline and takes the transmittance
// of the transfer function's opacity there, T = prod(1 - alpha_i)
// (emission-absorption, Max 1995, Eq. 10 discretised; the table's alpha
// is already corrected to the step uStep). The outline shows with weight
// T: in front of the volume fully, behind an opaque part not at all, and
// the same whatever method drew the frame. Everything is computed from
// gl_FragCoord and flat inputs, so a pixel is the same in every band.
#include "common_bindings.glsl"
#include "common_ray.glsl"

layout(binding = BINDING_VOLUME) uniform sampler3D uVolume;
layout(binding = BINDING_TRANSFER_FUNCTION) uniform sampler1D uTransferFunction;

uniform float uStep;  // world mm between samples
uniform float uValueScale;
uniform float uValueBias;
uniform float uTfSize;
uniform int uOcclude;     // 0: no volume texture, the outline is drawn on top
uniform float uOpacity;   // of the outline where nothing hides it

flat in vec3 vEdgeA;
flat in vec3 vEdgeB;
flat in vec3 vColour;

out vec4 fragColor;

// World distance along the ray to the point of the edge nearest to it
// (closest points of two lines, the edge's parameter clamped to its ends).
float distanceToEdge(Ray ray) {
    vec3 origin = (ray.origin - 0.5) * uBoxSize;
    vec3 d = ray.worldDir;
    vec3 e = vEdgeB - vEdgeA;
    vec3 w = origin - vEdgeA;
    float de = dot(d, e);
    float ee = dot(e, e);
    float s = 0.0;
    float denominator = ee - de * de;  // |d| = 1
    if (denominator > 1e-9 * max(ee, 1e-30)) s = clamp((dot(e, w) - dot(d, w) * de) / denominator, 0.0, 1.0);
    return dot(vEdgeA + s * e - origin, d);
}

float transmittanceTo(Ray ray, float tEnd) {
    float t0 = ray.tNear + 0.5 * uStep;
    int count = raySampleCount(t0, min(tEnd, ray.tFar), uStep);
    float transmittance = 1.0;
    for (int i = 0; i < count; ++i) {
        vec3 p = ray.origin + (t0 + float(i) * uStep) * ray.direction;
        float f = texture(uVolume, p).r * uValueScale + uValueBias;
        float u = (clamp(f, 0.0, 1.0) * (uTfSize - 1.0) + 0.5) / uTfSize;
        transmittance *= 1.0 - texture(uTransferFunction, u).a;
        if (transmittance < 1.0 / 512.0) return 0.0;  // below half an 8-bit step
    }
    return transmittance;
}

void main() {
    Ray ray = makeRay(gl_FragCoord.xy);
    float visible = 1.0;
    if (uOcclude != 0 && ray.tFar > ray.tNear) visible = transmittanceTo(ray, distanceToEdge(ray));
    fragColor = vec4(vColour, uOpacity * visible);
}
