#version 450 core
// Slice renderer: the accumulated slices over the background.
#include "common_bindings.glsl"

layout(binding = BINDING_SLICE_COLOR) uniform sampler2D uAccumulated;
uniform vec4 uBackground;

out vec4 fragColor;

void main() {
    vec4 acc = texelFetch(uAccumulated, ivec2(gl_FragCoord.xy), 0);
    fragColor = vec4(acc.rgb + (1.0 - acc.a) * uBackground.rgb,
                     1.0 - (1.0 - acc.a) * (1.0 - uBackground.a));
}
