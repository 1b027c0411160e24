// VOM depth map output of the ray cast (diaz2010 section 4.2, METHODS.md
// section 1 step 1), included by raycast.frag; empty unless VOM_DEPTH.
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

uint vomQuantise(float t) {
    float h = clamp(1.0 - (t - uVomNear) / uVomSpan, 1.0 / 65535.0, 1.0);
    return uint(round(h * 65535.0));
}

// Structure selection (diaz2010 4.5): the map keeps only hits whose scalar
// lies in uVomSelect (a value-range stand-in for a label volume); the
// full-ray depth is kept separately so halos are not painted where another
// structure is in front.
void vomWriteDepth(bool hit, vec3 p, float t) {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
#ifdef SHADING_PHONG
    float f = texture(uVolume, p).a * uValueScale + uValueBias;
#else
    float f = texture(uVolume, p).r * uValueScale + uValueBias;
#endif
    // Clamped as transfer() does: f = 1 can come out as 1 + 1e-7, which must
    // not drop the hit from a map that selects [0, 1].
    f = clamp(f, 0.0, 1.0);
    bool selected = f >= uVomSelect.x && f <= uVomSelect.y;
    uint q = hit ? vomQuantise(t) : 0u;
    bool inMap = hit && selected;
    imageStore(uVomSource, pixel, uvec4(inMap ? q : 0u, inMap ? 1u : 0u, 0u, 0u));
    imageStore(uVomRayDepth, pixel, uvec4(q, 0u, 0u, 0u));
}
#endif
