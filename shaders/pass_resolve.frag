#version 450 core
// Copies the mean of a frame's jittered passes (PassAccumulation: the passes
// were added into a float target with weight 1/passes) into the RGBA8 frame.
#include "common_bindings.glsl"

layout(binding = BINDING_PASS_ACCUMULATION) uniform sampler2D uAccumulated;

out vec4 fragColor;

void main() { fragColor = texelFetch(uAccumulated, ivec2(gl_FragCoord.xy), 0); }
