#version 450 core
// Composites the (blurred) visibility V onto the ray-cast colour as the
// reference does: pixel = C V(x) + (1 - A) background, C the premultiplied
// composite of the ray (recovered from the colour target, which already has
// the background added). Output "ao" writes V as grey instead.
#include "common_bindings.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = BINDING_VAO_COLOR) uniform sampler2D uColor;
layout(binding = BINDING_VAO_AO) uniform sampler2D uAo;
layout(binding = IMAGE_VAO_OUT, rgba8) uniform writeonly image2D uTarget;

uniform ivec2 uSize;
uniform ivec2 uRows;  // GL rows: the first and the count (a band of the frame, or all)
uniform vec4 uBackground;
uniform float uStrength;  // 0: no AO, 1: full
uniform int uOutputAo;

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy) + ivec2(0, uRows.x);
    if (pixel.x >= uSize.x || pixel.y >= min(uRows.x + uRows.y, uSize.y)) return;
    vec4 colour = texelFetch(uColor, pixel, 0);
    vec4 ao = texelFetch(uAo, pixel, 0);
    float visibility = ao.a != 0.0 ? mix(1.0, ao.r, uStrength) : 1.0;
    if (uOutputAo != 0) {
        imageStore(uTarget, pixel, vec4(vec3(visibility), 1.0));
        return;
    }
    vec3 background = (1.0 - ao.b) * uBackground.rgb;
    vec3 premultiplied = max(colour.rgb - background, vec3(0.0));
    imageStore(uTarget, pixel, vec4(premultiplied * visibility + background, colour.a));
}
