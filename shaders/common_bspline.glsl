// Cubic B-spline reconstruction of a 3D texture from trilinear fetches
// (Sigg and Hadwiger, "Fast third-order texture filtering", GPU Gems 2,
// ch. 20, 2005; docs/methods/baselines.md "Reconstruction"). The trilinear
// lookup is only C0: its kinks at every texel face show on shaded surfaces
// as terraces along the lattice (wood grain along thick slices). The cubic
// B-spline is C2 and approximating (it smooths over about one texel); its
// four weights per axis are folded into two linear fetches, whose positions
// carry the weights' ratio. Weights are non-negative, so a reconstructed
// value lies within its 4^3 texels' range (empty-space skipping relies on
// that, BrickGrid's two-voxel apron).

// Per axis, for texel-space position x (texel centres at index + 0.5):
// weights g0, g1 of the two fetches and their positions a, b (texel space).
void bsplineTaps(vec3 x, out vec3 g0, out vec3 g1, out vec3 a, out vec3 b) {
    vec3 c = x - 0.5;
    vec3 i = floor(c);
    vec3 f = c - i;
    vec3 w0 = (1.0 / 6.0) * (1.0 - f) * (1.0 - f) * (1.0 - f);
    vec3 w1 = (2.0 / 3.0) - 0.5 * f * f * (2.0 - f);
    vec3 w2 = (2.0 / 3.0) - 0.5 * (1.0 - f) * (1.0 - f) * (1.0 + f);
    vec3 w3 = (1.0 / 6.0) * f * f * f;
    g0 = w0 + w1;  // the fetch between texels i-1 and i
    g1 = w2 + w3;  // ... between i+1 and i+2
    // Texel j's centre is at j + 0.5: the first fetch lies between i - 0.5
    // and i + 0.5, the second between i + 1.5 and i + 2.5.
    a = i - 0.5 + w1 / g0;
    b = i + 1.5 + w3 / g1;
}

// Tricubic B-spline: 8 trilinear fetches.
vec4 textureBspline(sampler3D s, vec3 p) {
    vec3 size = vec3(textureSize(s, 0));
    vec3 g0, g1, a, b;
    bsplineTaps(p * size, g0, g1, a, b);
    a /= size;
    b /= size;
    vec4 s000 = texture(s, vec3(a.x, a.y, a.z));
    vec4 s100 = texture(s, vec3(b.x, a.y, a.z));
    vec4 s010 = texture(s, vec3(a.x, b.y, a.z));
    vec4 s110 = texture(s, vec3(b.x, b.y, a.z));
    vec4 s001 = texture(s, vec3(a.x, a.y, b.z));
    vec4 s101 = texture(s, vec3(b.x, a.y, b.z));
    vec4 s011 = texture(s, vec3(a.x, b.y, b.z));
    vec4 s111 = texture(s, vec3(b.x, b.y, b.z));
    vec4 z0 = g0.y * (g0.x * s000 + g1.x * s100) + g1.y * (g0.x * s010 + g1.x * s110);
    vec4 z1 = g0.y * (g0.x * s001 + g1.x * s101) + g1.y * (g0.x * s011 + g1.x * s111);
    return g0.z * z0 + g1.z * z1;
}

// Cubic B-spline along one axis (the thick one of anisotropic data), linear
// across it: 2 trilinear fetches.
vec4 textureBsplineAxis(sampler3D s, vec3 p, int axis) {
    vec3 size = vec3(textureSize(s, 0));
    vec3 g0, g1, a, b;
    bsplineTaps(p * size, g0, g1, a, b);
    vec3 pa = p;
    vec3 pb = p;
    pa[axis] = a[axis] / size[axis];
    pb[axis] = b[axis] / size[axis];
    return g0[axis] * texture(s, pa) + g1[axis] * texture(s, pb);
}

// The volume lookup of the ray casters, as the method's `reconstruction`
// parameter selects it (server/render/Reconstruction.cpp sets the defines).
vec4 textureVolume(sampler3D s, vec3 p) {
#if defined(RECONSTRUCTION_BSPLINE)
    return textureBspline(s, p);
#elif defined(RECONSTRUCTION_BSPLINE_AXIS)
    return textureBsplineAxis(s, p, RECONSTRUCTION_BSPLINE_AXIS);
#else
    return texture(s, p);
#endif
}
