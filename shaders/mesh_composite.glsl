// Scene meshes in the ray cast (docs/meshes.md), included by raycast.frag;
// empty unless MESH_DEPTH. The nearest mesh surface of the pixel (from
// mesh_surface.frag) is composited when the ray reaches its t: the volume
// in front stays over it, the volume behind is seen only through a mesh
// of opacity < 1. Blinn-Phong lit by the scene light; vao/vct then take
// their AO at the mesh surface with its normal (vao_ao.glsl).
#ifdef MESH_DEPTH
layout(binding = BINDING_MESH_SURFACE) uniform sampler2D uMeshSurface;
layout(binding = BINDING_MESH_COLOUR) uniform sampler2D uMeshColour;

uniform vec3 uMeshLightDir;     // unit, towards the light, volume local frame
uniform vec3 uMeshLightColour;  // colour * intensity

bool gMeshPending = false;  // a mesh lies on this ray and is not composited yet
bool gMeshComposited = false;
float gMeshT = 0.0;
vec3 gMeshNormal = vec3(0.0, 0.0, 1.0);
vec4 gMeshColour = vec4(0.0);

void meshLoad() {
    vec4 surface = texelFetch(uMeshSurface, ivec2(gl_FragCoord.xy), 0);
    gMeshPending = surface.w >= 0.0;
    gMeshT = surface.w;
    gMeshNormal = surface.xyz;
    gMeshColour = texelFetch(uMeshColour, ivec2(gl_FragCoord.xy), 0);
}

// Composites the mesh into acc once the ray reaches it (t >= its depth);
// true on that step.
bool meshReached(float t, vec3 viewDir, inout vec4 acc) {
    if (!gMeshPending || t < gMeshT) return false;
    gMeshPending = false;
    gMeshComposited = true;
    vec3 n = gMeshNormal;
    vec3 h = normalize(uMeshLightDir + viewDir);
    float diffuse = max(dot(n, uMeshLightDir), 0.0);
    float specular = pow(max(dot(n, h), 0.0), 32.0);
    vec3 lit = gMeshColour.rgb * (0.25 + 0.75 * diffuse) * uMeshLightColour +
               0.25 * specular * uMeshLightColour;
    float alpha = gMeshColour.a;
    acc.rgb += (1.0 - acc.a) * alpha * lit;
    acc.a += (1.0 - acc.a) * alpha;
    return true;
}

// Whether the first hit at t is the mesh surface (AO then uses its normal).
bool meshIsFirstHit(float t) {
    return gMeshComposited && t == gMeshT;
}
#endif
