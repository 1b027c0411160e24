#version 450 core
// Cubic B-spline prefilter along one axis, in place (Unser, Aldroubi and
// Eden, "B-spline signal processing: Part II", IEEE Trans. Signal Process.
// 41(2), 1993; Ruijters, ter Haar Romeny and Suetens, "Efficient GPU-based
// texture interpolation using uniform B-splines", J. Graphics Tools 13(4),
// 2008). Run once per axis, it turns samples s into coefficients c whose
// cubic B-spline (common_bspline.glsl's textureBspline) passes through the
// samples: sum_k c[k] B3(x - k) = s at every texel centre. The approximating
// B-spline of the samples themselves smooths over about a texel; this one
// interpolates, and stays C2.
//
// The inverse of the sampled kernel (1/6, 4/6, 1/6) is a causal and an
// anticausal first-order recursion with the pole z = sqrt(3) - 2 and the gain
// lambda = (1 - z)(1 - 1/z) = 6:
//   c+[k] = lambda * s[k] + z * c+[k-1]
//   c[k]  = z * (c[k+1] - c+[k])
// Boundaries: beyond a face the light enters through the texture's border
// is white, so the signal is taken as 1 there; beyond the others it
// continues the last sample s_e (the lookups stop at the last cell centre
// there). For a constant v beyond a face, c+ tends to A v, A = lambda /
// (1 - z): c+[-1] = A v_low, and c+ beyond the last sample decays from its
// last value B to A v_high as z^(j+1), which sums to
//   c[N] = -A v z / (1 - z) - (B - A v) z^2 / (1 - z^2),
// and the anticausal recursion gives c[N-1] ... c[0] and c[-1]. The texture
// has an apron of one cell on every side for c[-1] and c[N]: without it a
// cell at a face beside a shadow (T = 0 inside, 1 outside) is off by up to
// 0.2 (c[-1] = 1.27, not the border's 1). Beyond the apron the coefficients
// approach 1 as |z|^j: the border's 1 is off by at most 0.27 x that at
// weight <= 1/6, and only in the outer half cell.
//
// One invocation per line along uAxis, its other two coordinates spanning
// uLineMin ... uLineMax - 1 in texels (the aprons of the axes filtered
// already hold coefficients, those of the others 1, which stays 1). The
// samples are at texels 1 ... N, the coefficients go to 0 ... N + 1. The
// image holds c+ / A between the two recursions: 16-bit floats, and c+ / A
// lies within about the samples' range, where they resolve 5e-4 (c+ itself
// reaches 4.7, where they resolve 4e-3).
#include "common_bindings.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = IMAGE_LIGHTVOL, rgba16f) uniform restrict image3D uVolume;

uniform ivec3 uDims;  // the grid of samples, N per axis; the image has N + 2
uniform int uAxis;    // the axis filtered
uniform int uAxisU;   // the two others, spanned by the dispatch
uniform int uAxisV;
uniform ivec2 uLineMin;  // texel range of the lines along uAxisU, uAxisV
uniform ivec2 uLineMax;
// 1: beyond the low (x) or high (y) face the signal is 1, the white light
// entering there; 0: it continues the line's last sample (the lookups stop
// at the last cell centre on faces the light leaves through).
uniform ivec2 uWhiteBeyond;

const float Z = -0.26794919243;  // sqrt(3) - 2
const float LAMBDA = 6.0;

void main() {
    ivec3 texel = ivec3(0);
    texel[uAxisU] = uLineMin.x + int(gl_GlobalInvocationID.x);
    texel[uAxisV] = uLineMin.y + int(gl_GlobalInvocationID.y);
    if (texel[uAxisU] >= uLineMax.x || texel[uAxisV] >= uLineMax.y) return;
    const int n = uDims[uAxis];
    const vec4 a = vec4(LAMBDA / (1.0 - Z));  // the fixed point of c+ for a constant 1
    texel[uAxis] = 1;
    const vec4 aLow = uWhiteBeyond.x != 0 ? a : a * imageLoad(uVolume, texel);
    texel[uAxis] = n;
    const vec4 aHigh = uWhiteBeyond.y != 0 ? a : a * imageLoad(uVolume, texel);

    vec4 causal = aLow;
    for (int k = 1; k <= n; ++k) {
        texel[uAxis] = k;
        causal = LAMBDA * imageLoad(uVolume, texel) + Z * causal;
        imageStore(uVolume, texel, causal / a);
    }
    vec4 c = -aHigh * (Z / (1.0 - Z)) - (causal - aHigh) * (Z * Z / (1.0 - Z * Z));
    texel[uAxis] = n + 1;
    imageStore(uVolume, texel, c);
    for (int k = n; k >= 1; --k) {
        texel[uAxis] = k;
        c = Z * (c - a * imageLoad(uVolume, texel));
        imageStore(uVolume, texel, c);
    }
    texel[uAxis] = 0;
    imageStore(uVolume, texel, Z * (c - aLow));
}
