#include "render/sat/SatLevel.h"

#include <algorithm>
#include <cmath>
#include <new>
#include <string>

#include "obscura/util/ParallelRanges.h"

namespace obscura {

glm::ivec3 satTableDims(glm::ivec3 volumeDims, int factor) {
    return (volumeDims + (factor - 1)) / factor;
}

std::size_t satTableBytes(glm::ivec3 volumeDims, int factor) {
    const glm::ivec3 d = satTableDims(volumeDims, factor);
    return static_cast<std::size_t>(d.x) * static_cast<std::size_t>(d.y) *
           static_cast<std::size_t>(d.z) * sizeof(std::uint32_t);
}

int satTableFactor(glm::ivec3 volumeDims, std::size_t budgetBytes) {
    const double share = SAT_TABLE_BUDGET_SHARE * static_cast<double>(budgetBytes);
    int factor = 1;
    while (
        factor<SAT_TABLE_COARSEST&& static_cast<double>(satTableBytes(volumeDims, factor))> share)
        factor *= 2;
    return factor;
}

std::vector<std::uint32_t> densityValuesOf(const VolumeTexture& scalar) {
    const bool eightBit = scalar.internalFormat() == GL_R8;
    std::vector<std::uint32_t> values(eightBit ? 256 : 65536);
    for (std::size_t q = 0; q < values.size(); ++q)
        values[q] = static_cast<std::uint32_t>(eightBit ? q * 257 : q);
    return values;
}

namespace {

// Texels of slice z as VolumeTexture::create stores them.
void texelsOfSlice(const Volume& volume, int z, const ValueRange& range,
                   std::vector<std::uint32_t>& out) {
    const std::size_t slice = static_cast<std::size_t>(volume.dims.x) * volume.dims.y;
    out.resize(slice);
    if (volume.type == ScalarType::UInt8) {
        const std::uint8_t* in = volume.dataAs<std::uint8_t>() + slice * z;
        std::copy(in, in + slice, out.begin());
        return;
    }
    std::size_t i = 0;
    for (int y = 0; y < volume.dims.y; ++y)
        for (int x = 0; x < volume.dims.x; ++x)
            out[i++] = normalisedTexel(volume.valueAt(x, y, z), range);
}

// Coarse slices [begin, end): each cell's mean of valueOf over its voxels
// (fewer at the volume's far faces).
void averageSlices(const Volume& volume, int factor, const std::vector<std::uint32_t>& valueOf,
                   std::size_t begin, std::size_t end, std::vector<std::uint16_t>& out) {
    const glm::ivec3 v = volume.dims;
    const glm::ivec3 c = satTableDims(v, factor);
    const ValueRange range = volume.valueRange();
    std::vector<std::uint64_t> sums(static_cast<std::size_t>(c.x) * c.y);
    std::vector<std::uint32_t> counts(sums.size());
    std::vector<std::uint32_t> texels;
    for (std::size_t cz = begin; cz < end; ++cz) {
        std::fill(sums.begin(), sums.end(), 0);
        std::fill(counts.begin(), counts.end(), 0);
        const int z0 = static_cast<int>(cz) * factor;
        for (int z = z0; z < std::min(v.z, z0 + factor); ++z) {
            texelsOfSlice(volume, z, range, texels);
            for (int y = 0; y < v.y; ++y) {
                const std::size_t row = static_cast<std::size_t>(y / factor) * c.x;
                const std::uint32_t* in = texels.data() + static_cast<std::size_t>(y) * v.x;
                for (int x = 0; x < v.x; ++x) {
                    sums[row + x / factor] += valueOf[in[x]];
                    ++counts[row + x / factor];
                }
            }
        }
        std::uint16_t* to = out.data() + cz * sums.size();
        for (std::size_t i = 0; i < sums.size(); ++i)
            to[i] = static_cast<std::uint16_t>((sums[i] + counts[i] / 2) / counts[i]);
    }
}

}  // namespace

Result<std::shared_ptr<VolumeTexture>> coarseSatSource(
    const Volume& volume, const VolumeTexture& scalar, int factor,
    const std::vector<std::uint32_t>& valueOfTexel) {
    const std::size_t texelValues = volume.type == ScalarType::UInt8 ? 256 : 65536;
    if ((factor != 2 && factor != 4) || valueOfTexel.size() != texelValues ||
        volume.dims != scalar.dims())
        return makeError("coarseSatSource(): factor " + std::to_string(factor) + ", " +
                         std::to_string(valueOfTexel.size()) + " values, or another volume");
    if (std::any_of(valueOfTexel.begin(), valueOfTexel.end(),
                    [](std::uint32_t value) { return value > 65535; }))
        return makeError("coarseSatSource(): a value above 65535");
    const glm::ivec3 c = satTableDims(volume.dims, factor);
    std::vector<std::uint16_t> texels;
    try {
        texels.resize(static_cast<std::size_t>(c.x) * c.y * c.z);
    } catch (const std::bad_alloc&) {
        return makeError("coarseSatSource(): out of memory for " + std::to_string(c.x) + "x" +
                         std::to_string(c.y) + "x" + std::to_string(c.z) + " cells");
    }
    (void)volume.valueRange();  // computed once here, not by every thread at once
    FirstFailure failure;
    parallelRanges(static_cast<std::size_t>(c.z), 8, [&](std::size_t begin, std::size_t end) {
        try {
            averageSlices(volume, factor, valueOfTexel, begin, end, texels);
        } catch (const std::bad_alloc&) {
            failure.set(makeError("coarseSatSource(): out of memory averaging slices"));
        }
    });
    if (failure.failed()) return failure.take().error();
    return VolumeTexture::createR16(c, texels, scalar.valueScale(), scalar.valueBias());
}

}  // namespace obscura
