#version 450 core
// Depth-aware (bilateral) blur of the AO buffer (birger2012 section 3.2,
// docs/methods/vao.md): a Gaussian over (2r+1)^2 pixels whose
// weights also fall off with the difference of first-hit depth, so AO is
// smoothed along a surface but not across a depth edge. Pixels without a
// shaded point (w = 0) neither receive nor give.
// Texel layout: r = visibility, g = first-hit depth (mm), b = alpha, a = hit.
#include "common_bindings.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = BINDING_VAO_AO) uniform sampler2D uAoIn;
layout(binding = IMAGE_VAO_OUT, rgba32f) uniform writeonly image2D uAoOut;

uniform ivec2 uSize;
uniform ivec2 uRows;  // GL rows: the first and the count (a band of the frame, or all)
uniform int uRadius;         // pixels; 0 copies
uniform float uDepthSigma;   // mm

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy) + ivec2(0, uRows.x);
    if (pixel.x >= uSize.x || pixel.y >= min(uRows.x + uRows.y, uSize.y)) return;
    vec4 centre = texelFetch(uAoIn, pixel, 0);
    if (centre.a == 0.0 || uRadius == 0) {
        imageStore(uAoOut, pixel, centre);
        return;
    }
    float sigmaSpace = max(0.5 * float(uRadius), 0.5);
    float spatial = -0.5 / (sigmaSpace * sigmaSpace);
    float sum = 0.0;
    float weights = 0.0;
    for (int dy = -uRadius; dy <= uRadius; ++dy)
        for (int dx = -uRadius; dx <= uRadius; ++dx) {
            ivec2 q = pixel + ivec2(dx, dy);
            if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, uSize))) continue;
            vec4 n = texelFetch(uAoIn, q, 0);
            if (n.a == 0.0) continue;
            float dz = (n.g - centre.g) / uDepthSigma;
            float w = exp(spatial * float(dx * dx + dy * dy) - 0.5 * dz * dz);
            sum += w * n.r;
            weights += w;
        }
    imageStore(uAoOut, pixel, vec4(sum / weights, centre.gba));
}
