#version 450 core
// Shows a reference accumulation's mean (ReferencePass): every pixel but the
// band the method's own pass draws this frame, which it scissors to. On
// llvmpipe the method's shader paid about 230 ns a pixel for this copy
// (image loads in a large program), so a one-row band of a 2048² frame took
// a second; this pass takes a few nanoseconds a pixel.
#include "common_bindings.glsl"

layout(binding = BINDING_REFERENCE_MEAN) uniform sampler2D uMeanImage;
// Pixels from here on (this row from this column, the rows above whole)
// have no sample yet, the first batch being drawn band by band: they show
// nothing, as a cleared accumulation did.
uniform ivec2 uUnsampledFrom;

out vec4 fragColor;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    bool unsampled = pixel.y > uUnsampledFrom.y ||
                     (pixel.y == uUnsampledFrom.y && pixel.x >= uUnsampledFrom.x);
    fragColor = unsampled ? vec4(0.0) : texelFetch(uMeanImage, pixel, 0);
}
