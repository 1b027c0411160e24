#version 450 core
// The nearest mesh surface per pixel: the viewer-facing normal in the
// volume's local frame and the ray distance t, measured as raycast.frag
// measures it (from the eye for perspective, from the eye plane for
// orthographic views), so the ray cast can stop exactly there.
in vec3 vLocal;
in vec3 vNormal;

uniform vec3 uEye;
uniform vec3 uForward;
uniform int uOrthographic;
uniform vec4 uColour;  // rgb, opacity

layout(location = 0) out vec4 outSurface;  // normal, t
layout(location = 1) out vec4 outColour;

void main() {
    vec3 toEye = uEye - vLocal;
    float t = uOrthographic != 0 ? dot(-toEye, uForward) : length(toEye);
    vec3 viewDir = uOrthographic != 0 ? -uForward : toEye / max(t, 1e-20);
    float length2 = dot(vNormal, vNormal);
    vec3 n = length2 > 0.0 ? vNormal * inversesqrt(length2) : viewDir;
    // Two-sided: meshes need not be closed or consistently wound.
    n = dot(n, viewDir) < 0.0 ? -n : n;
    outSurface = vec4(n, t);
    outColour = uColour;
}
