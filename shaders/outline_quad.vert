#version 450 core
// Plane outlines over a finished frame (docs/mpr.md section 10): one quad
// per polygon edge, built on the CPU in window pixels (origin bottom-left,
// as gl_FragCoord), so every band of a frame drawn in slices rasterises
// the same fragments.
layout(location = 0) in vec2 aPixel;
layout(location = 1) in vec3 aEdgeA;  // the edge's ends, volume local frame, mm
layout(location = 2) in vec3 aEdgeB;
layout(location = 3) in vec3 aColour;

uniform vec2 uViewport;

flat out vec3 vEdgeA;
flat out vec3 vEdgeB;
flat out vec3 vColour;

void main() {
    vEdgeA = aEdgeA;
    vEdgeB = aEdgeB;
    vColour = aColour;
    gl_Position = vec4(aPixel / uViewport * 2.0 - 1.0, 0.0, 1.0);
}
