#version 450 core
// lhist preprocessing on the GPU: the local histograms of Eq. 2
// (ropinski2008; docs/methods/lhist-preprocessing.md section 1) of every
// voxel of a slab of slices, already packed (section 3.2):
//   LH_j(x) = sum over y in S_r(x), y != x, f(y) in bin j of 1 / (|x - y| / d_min)^2
// split into the forward and backward hemisphere by the plane through x
// normal to the gradient of f (plane voxels count half in each), divided by
// the hemisphere's voxel count, then mapped through the packing's shares.
// The same arithmetic as LocalHistogramKernel::compute (the CPU path, the
// reference of LhistGpuGLTest): gradient by central differences per d_min,
// one-sided on the faces; voxels outside the volume add nothing.
#include "common_bindings.glsl"

layout(local_size_x = 64) in;

// Per voxel: its bin (low 16 bits) and f, x fastest.
layout(std430, binding = SSBO_LHIST_VOXELS) readonly buffer Voxels {
    uint gBin[];
};
layout(std430, binding = SSBO_LHIST_VALUES) readonly buffer Values {
    float gValue[];
};
// Per sphere offset: xyz = position in d_min, w = weight 1/|p|^2; and its
// voxel step (xyz) with |p| as float bits (w).
layout(std430, binding = SSBO_LHIST_OFFSETS) readonly buffer Offsets {
    vec4 gOffset[];
};
layout(std430, binding = SSBO_LHIST_STEPS) readonly buffer Steps {
    ivec4 gStep[];
};
// Per original bin b: shares gShare[gShareBegin[b] .. gShareBegin[b + 1]),
// each (packed bin, fraction).
layout(std430, binding = SSBO_LHIST_SHARE_BEGIN) readonly buffer ShareBegin {
    uint gShareBegin[];
};
layout(std430, binding = SSBO_LHIST_SHARES) readonly buffer Shares {
    vec2 gShare[];
};
// Per voxel of the slab: packed forward histogram, then backward.
layout(std430, binding = SSBO_LHIST_OUT) buffer Out {
    float gOut[];
};

uniform ivec3 uDims;
uniform int uZBegin;            // first slice of the slab
uniform int uSlabVoxels;        // voxels in the slab
uniform int uOffsetCount;
uniform int uPackedBins;
uniform float uNormalisation;   // 1 / (hemisphere voxel count)
uniform vec3 uSpacingOverMin;   // spacing / d_min per axis
uniform ivec3 uExtent;          // largest |step| per axis

int voxelIndex(ivec3 p) { return (p.z * uDims.y + p.y) * uDims.x + p.x; }

float gradientAxis(ivec3 p, int axis) {
    ivec3 unit = ivec3(equal(ivec3(0, 1, 2), ivec3(axis)));
    int i = p[axis];
    int lo = max(0, i - 1);
    int hi = min(uDims[axis] - 1, i + 1);
    if (hi == lo) return 0.0;
    float a = gValue[voxelIndex(p + unit * (lo - i))];
    float b = gValue[voxelIndex(p + unit * (hi - i))];
    return (b - a) / (float(hi - lo) * uSpacingOverMin[axis]);
}

// Adds one neighbour to both hemispheres (weights wf, wb; one of them 0
// unless it lies on the plane) through its bin's shares, in one loop for
// both (branch-free; with one call per hemisphere in the plane branch, the
// plane neighbours' backward half went missing on llvmpipe).
void addShares(int forward, int backward, uint original, float wf, float wb) {
    for (uint s = gShareBegin[original]; s < gShareBegin[original + 1u]; ++s) {
        int bin = int(gShare[s].x);
        gOut[forward + bin] += gShare[s].y * wf;
        gOut[backward + bin] += gShare[s].y * wb;
    }
}

void main() {
    int local = int(gl_GlobalInvocationID.x);
    if (local >= uSlabVoxels) return;
    int sliceVoxels = uDims.x * uDims.y;
    ivec3 p = ivec3(local % uDims.x, (local / uDims.x) % uDims.y, uZBegin + local / sliceVoxels);
    int forward = local * 2 * uPackedBins;
    int backward = forward + uPackedBins;
    for (int k = 0; k < 2 * uPackedBins; ++k) gOut[forward + k] = 0.0;

    vec3 g = vec3(gradientAxis(p, 0), gradientAxis(p, 1), gradientAxis(p, 2));
    if (dot(g, g) < 1e-12) g = vec3(0.0, 0.0, 1.0);
    float planeTolerance = 1e-5 * length(g);
    bool inside = all(greaterThanEqual(p - uExtent, ivec3(0))) && all(lessThan(p + uExtent, uDims));
    for (int k = 0; k < uOffsetCount; ++k) {
        ivec3 q = p + gStep[k].xyz;
        if (!inside && (any(lessThan(q, ivec3(0))) || any(greaterThanEqual(q, uDims)))) continue;
        uint bin = gBin[voxelIndex(q)] & 0xffffu;
        vec4 o = gOffset[k];
        float side = dot(o.xyz, g);
        float tolerance = planeTolerance * intBitsToFloat(gStep[k].w);
        float wf = side > tolerance ? o.w : (side < -tolerance ? 0.0 : 0.5 * o.w);
        addShares(forward, backward, bin, wf, o.w - wf);
    }
    for (int k = 0; k < 2 * uPackedBins; ++k) gOut[forward + k] *= uNormalisation;
}
