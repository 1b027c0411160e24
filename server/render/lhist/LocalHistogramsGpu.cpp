#include "render/lhist/LocalHistogramsGpu.h"

#include <algorithm>
#include <cstring>

#include "render/ShaderBindings.h"

namespace obscura {
namespace {

template <typename T>
GlBuffer upload(const std::vector<T>& data) {
    GlBuffer buffer = createBuffer();
    // An empty buffer store is not allowed; one element of padding is harmless.
    const std::size_t bytes = std::max<std::size_t>(data.size() * sizeof(T), sizeof(T));
    std::vector<T> padded = data;
    padded.resize(bytes / sizeof(T));
    glNamedBufferStorage(buffer.id(), static_cast<GLsizeiptr>(bytes), padded.data(), 0);
    return buffer;
}

}  // namespace

Result<LocalHistogramsGpu> LocalHistogramsGpu::create(const BinnedVolume& volume,
                                                      const LocalHistogramKernel& kernel,
                                                      const HistogramPacking& packing,
                                                      glm::dvec3 spacing) {
    auto program = GlProgram::build({{GL_COMPUTE_SHADER, "lhist_histograms.comp"}});
    if (!program) return program.error();
    LocalHistogramsGpu gpu;
    gpu.mProgram = std::move(*program);
    gpu.mDims = volume.dims();
    const double minSpacing = std::min({spacing.x, spacing.y, spacing.z});
    gpu.mSpacingOverMin = glm::vec3(spacing / minSpacing);
    gpu.mPackedBins = packing.packedBins();
    gpu.mNormalisation = kernel.normalisation();

    const std::size_t voxels = static_cast<std::size_t>(gpu.mDims.x) * gpu.mDims.y * gpu.mDims.z;
    std::vector<std::uint32_t> bins(voxels);
    std::vector<float> values(voxels);
    for (int z = 0, i = 0; z < gpu.mDims.z; ++z)
        for (int y = 0; y < gpu.mDims.y; ++y)
            for (int x = 0; x < gpu.mDims.x; ++x, ++i) {
                bins[static_cast<std::size_t>(i)] = volume.binAt(static_cast<std::size_t>(i));
                values[static_cast<std::size_t>(i)] = volume.valueAt(x, y, z);
            }
    std::vector<glm::vec4> offsets;
    std::vector<glm::ivec4> steps;
    for (const SphereOffset& o : kernel.offsets()) {
        offsets.emplace_back(o.position, o.weight);
        int lengthBits = 0;
        std::memcpy(&lengthBits, &o.length, sizeof lengthBits);
        steps.emplace_back(o.step, lengthBits);
        gpu.mExtent = glm::max(gpu.mExtent, glm::abs(o.step));
    }
    gpu.mOffsetCount = static_cast<int>(offsets.size());
    std::vector<std::uint32_t> shareBegin;
    std::vector<glm::vec2> shares;
    for (int b = 0; b < packing.bins(); ++b) {
        shareBegin.push_back(static_cast<std::uint32_t>(shares.size()));
        for (const HistogramPacking::Share& s : packing.sharesOf(b))
            shares.emplace_back(static_cast<float>(s.packed), s.fraction);
    }
    shareBegin.push_back(static_cast<std::uint32_t>(shares.size()));
    gpu.mVoxels = upload(bins);
    gpu.mValues = upload(values);
    gpu.mOffsets = upload(offsets);
    gpu.mSteps = upload(steps);
    gpu.mShareBegin = upload(shareBegin);
    gpu.mShares = upload(shares);
    return gpu;
}

Result<std::vector<float>> LocalHistogramsGpu::compute(int zBegin, int zEnd) const {
    zBegin = std::max(zBegin, 0);
    zEnd = std::min(zEnd, mDims.z);
    if (zEnd <= zBegin) return std::vector<float>{};
    const std::size_t slabVoxels = static_cast<std::size_t>(mDims.x) * mDims.y * (zEnd - zBegin);
    const std::size_t floats = slabVoxels * 2 * static_cast<std::size_t>(mPackedBins);
    if (floats > MAX_SLAB_FLOATS)
        return makeError("LocalHistogramsGpu::compute(): slab of " + std::to_string(floats) +
                         " floats exceeds the limit; use fewer slices");
    GlBuffer out = createBuffer();
    glNamedBufferStorage(out.id(), static_cast<GLsizeiptr>(floats * sizeof(float)), nullptr,
                         GL_DYNAMIC_STORAGE_BIT);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, SSBO_LHIST_VOXELS, mVoxels.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, SSBO_LHIST_VALUES, mValues.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, SSBO_LHIST_OFFSETS, mOffsets.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, SSBO_LHIST_STEPS, mSteps.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, SSBO_LHIST_SHARE_BEGIN, mShareBegin.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, SSBO_LHIST_SHARES, mShares.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, SSBO_LHIST_OUT, out.id());
    mProgram.use();
    mProgram.set("uDims", mDims);
    mProgram.set("uZBegin", zBegin);
    mProgram.set("uSlabVoxels", static_cast<int>(slabVoxels));
    mProgram.set("uOffsetCount", mOffsetCount);
    mProgram.set("uPackedBins", mPackedBins);
    mProgram.set("uNormalisation", mNormalisation);
    mProgram.set("uSpacingOverMin", mSpacingOverMin);
    mProgram.set("uExtent", mExtent);
    glDispatchCompute(static_cast<GLuint>((slabVoxels + 63) / 64), 1, 1);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    std::vector<float> result(floats);
    glGetNamedBufferSubData(out.id(), 0, static_cast<GLsizeiptr>(floats * sizeof(float)),
                            result.data());
    for (GLuint b = SSBO_LHIST_VOXELS; b <= SSBO_LHIST_OUT; ++b)
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, b, 0);
    glUseProgram(0);
    return result;
}

}  // namespace obscura
