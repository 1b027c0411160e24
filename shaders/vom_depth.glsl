// VOM depth map output of the ray cast (diaz2010 section 4.2,
// docs/methods/vom.md), included by raycast.frag; empty unless VOM_DEPTH.
// Depth is stored as closeness h = 1 - (t - near) / span in (0, 1], so that
// closer is larger and the background is 0, which is what Eq. 7 and 11
// assume (avg - depth > 0 where neighbours are in front / outside the
// object). Quantised to 16 bits: the 2D SAT stays exact in 32 bits for
// regions up to 255^2 pixels.
#ifdef VOM_DEPTH
layout(binding = IMAGE_VOM_SAT, rg32ui) uniform writeonly uimage2D uVomSource;
layout(binding = IMAGE_VOM_RAY_DEPTH, r32ui) uniform writeonly uimage2D uVomRayDepth;
uniform float uVomNear;   // world t of closeness 1
uniform float uVomSpan;   // world t range mapped to (0, 1]
uniform vec2 uVomSelect;  // structure selection: f range of the first hit kept in the map
#ifdef VOM_LABELS
// Structure selection by a label volume (nearest: ids are not interpolated).
layout(binding = BINDING_VOM_LABELS) uniform usampler3D uVomLabels;
uniform int uVomStructure;  // the selected id (> 0)
#endif

#ifdef VOM_LABELS
// Whether the hit belongs to the selected structure: a voxel of its
// trilinear cell carries the id. The hit lies where the interpolated scalar
// crosses the TF, up to half a voxel outside the structure's voxels, so the
// voxel containing it is often already background.
bool vomHitInStructure(vec3 p) {
    ivec3 size = textureSize(uVomLabels, 0);
    ivec3 base = ivec3(floor(p * vec3(size) - 0.5));
    for (int i = 0; i < 8; ++i) {
        ivec3 voxel = clamp(base + ivec3(i & 1, (i >> 1) & 1, i >> 2), ivec3(0), size - 1);
        if (int(texelFetch(uVomLabels, voxel, 0).r) == uVomStructure) return true;
    }
    return false;
}
#endif

uint vomQuantise(float t) {
    float h = clamp(1.0 - (t - uVomNear) / uVomSpan, 1.0 / 65535.0, 1.0);
    return uint(round(h * 65535.0));
}

// Structure selection (diaz2010 4.5): the map keeps only hits whose scalar
// lies in uVomSelect and, with VOM_LABELS, whose voxel carries the selected
// structure id (the paper's extra fetch to the texture of identifiers); the
// full-ray depth is kept separately so halos are not painted where another
// structure is in front.
void vomWriteDepth(bool hit, vec3 p, float t) {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
#ifdef SHADING_PHONG
    float f = volumeScalar(p) * uValueScale + uValueBias;
#else
    float f = texture(uVolume, p).r * uValueScale + uValueBias;
#endif
    // Clamped as transfer() does: f = 1 can come out as 1 + 1e-7, which must
    // not drop the hit from a map that selects [0, 1].
    f = clamp(f, 0.0, 1.0);
    bool selected = f >= uVomSelect.x && f <= uVomSelect.y;
#ifdef VOM_LABELS
    selected = selected && vomHitInStructure(p);
#endif
    uint q = hit ? vomQuantise(t) : 0u;
    bool inMap = hit && selected;
    imageStore(uVomSource, pixel, uvec4(inMap ? q : 0u, inMap ? 1u : 0u, 0u, 0u));
    imageStore(uVomRayDepth, pixel, uvec4(q, 0u, 0u, 0u));
}
#endif
