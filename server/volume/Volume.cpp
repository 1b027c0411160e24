#include "obscura/volume/Volume.h"

#include <sys/mman.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "obscura/util/Check.h"

namespace obscura {

std::size_t bytesPerVoxel(ScalarType type) {
    switch (type) {
        case ScalarType::UInt8:
            return 1;
        case ScalarType::UInt16:
        case ScalarType::Int16:
            return 2;
        case ScalarType::Float32:
            return 4;
    }
    return 1;
}

const char* scalarTypeName(ScalarType type) {
    switch (type) {
        case ScalarType::UInt8:
            return "uint8";
        case ScalarType::UInt16:
            return "uint16";
        case ScalarType::Int16:
            return "int16";
        case ScalarType::Float32:
            return "float32";
    }
    return "unknown";
}

namespace {

// Large voxel buffers ask for transparent huge pages before they are first
// touched, so the kernel faults them in 2 MiB at a time, not 4 KiB: on this
// virtual machine a 4 KiB fault costs about 9 us, and zero-filling a
// bricked dataset's 192 MiB proxy took 450 ms of its 1 s open (with the
// advice: see docs/large-volumes.md). Advice only: where the kernel has no
// huge pages to give (or says no), the buffer is the same, only slower.
constexpr std::size_t HUGE_PAGE_BYTES = std::size_t(2) << 20;
constexpr std::size_t HUGE_PAGE_ADVICE_MIN = std::size_t(16) << 20;

void adviseHugePages(const std::vector<std::byte>& buffer) {
#ifdef MADV_HUGEPAGE
    const auto start = reinterpret_cast<std::uintptr_t>(buffer.data());
    const std::uintptr_t begin = (start + HUGE_PAGE_BYTES - 1) & ~(HUGE_PAGE_BYTES - 1);
    const std::uintptr_t end = (start + buffer.capacity()) & ~(HUGE_PAGE_BYTES - 1);
    if (end > begin) (void)::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
    (void)buffer;
#endif
}

}  // namespace

Volume::Volume(glm::ivec3 dimensions, ScalarType scalarType) : dims(dimensions), type(scalarType) {
    OBSCURA_CHECK_GT(dims.x, 0);
    OBSCURA_CHECK_GT(dims.y, 0);
    OBSCURA_CHECK_GT(dims.z, 0);
    const std::size_t bytes = voxelCount() * bytesPerVoxel(type);
    voxels.reserve(bytes);  // allocated, not yet touched
    if (bytes >= HUGE_PAGE_ADVICE_MIN) adviseHugePages(voxels);
    voxels.resize(bytes);
}

std::size_t Volume::voxelCount() const {
    if (dims.x <= 0 || dims.y <= 0 || dims.z <= 0) return 0;
    return static_cast<std::size_t>(dims.x) * static_cast<std::size_t>(dims.y) *
           static_cast<std::size_t>(dims.z);
}

namespace {

std::size_t linearIndex(const Volume& v, int x, int y, int z) {
#ifndef NDEBUG
    OBSCURA_CHECK(x >= 0 && x < v.dims.x);
    OBSCURA_CHECK(y >= 0 && y < v.dims.y);
    OBSCURA_CHECK(z >= 0 && z < v.dims.z);
    OBSCURA_CHECK_EQ(v.voxels.size(), v.voxelCount() * bytesPerVoxel(v.type));
#endif
    return (static_cast<std::size_t>(z) * static_cast<std::size_t>(v.dims.y) +
            static_cast<std::size_t>(y)) *
               static_cast<std::size_t>(v.dims.x) +
           static_cast<std::size_t>(x);
}

template <typename T>
T clampToType(double value) {
    if constexpr (std::numeric_limits<T>::is_integer) {
        if (std::isnan(value)) return T{0};
        const double lo = static_cast<double>(std::numeric_limits<T>::min());
        const double hi = static_cast<double>(std::numeric_limits<T>::max());
        return static_cast<T>(std::lround(std::clamp(value, lo, hi)));
    } else {
        const double hi = static_cast<double>(std::numeric_limits<T>::max());
        if (std::isnan(value)) return static_cast<T>(value);
        return static_cast<T>(std::clamp(value, -hi, hi));
    }
}

template <typename T>
ValueRange rangeOf(const T* data, std::size_t count) {
    if (count == 0) return {};
    T lo = std::numeric_limits<T>::max();
    T hi = std::numeric_limits<T>::lowest();
    bool any = false;
    for (std::size_t i = 0; i < count; ++i) {
        const T v = data[i];
        if constexpr (!std::numeric_limits<T>::is_integer) {
            // NaN/Inf would poison the range and every normalised value after it.
            if (!std::isfinite(v)) continue;
        }
        lo = std::min(lo, v);
        hi = std::max(hi, v);
        any = true;
    }
    if (!any) return {};
    return {static_cast<double>(lo), static_cast<double>(hi)};
}

template <typename T>
void accumulate(const T* data, std::size_t count, ValueRange range,
                std::vector<std::uint64_t>& bins) {
    const double width = range.max - range.min;
    const double scale = width > 0.0 ? static_cast<double>(bins.size()) / width : 0.0;
    const std::size_t last = bins.size() - 1;
    for (std::size_t i = 0; i < count; ++i) {
        const double v = static_cast<double>(data[i]);
        if (!std::isfinite(v)) continue;
        const double pos = (v - range.min) * scale;
        const std::size_t bin = pos <= 0.0 ? 0 : std::min(last, static_cast<std::size_t>(pos));
        ++bins[bin];
    }
}

// Integer voxels: one count per stored value first (a table of at most 64 Ki
// entries that stays in cache), then each value's count into its bin. The
// same bins as `accumulate`, 3x sooner on a 192 MiB uint16 volume (it was a
// fifth of a bricked dataset's open), and the range comes with it.
template <typename T>
std::vector<std::uint64_t> countValues(const T* data, std::size_t count) {
    static_assert(std::numeric_limits<T>::is_integer && sizeof(T) <= 2);
    using Index = std::make_unsigned_t<T>;
    constexpr Index OFFSET =
        std::numeric_limits<T>::is_signed ? Index(1) << (8 * sizeof(T) - 1) : Index(0);
    std::vector<std::uint64_t> counts(std::size_t(1) << (8 * sizeof(T)), 0);
    for (std::size_t i = 0; i < count; ++i)
        ++counts[static_cast<Index>(static_cast<Index>(data[i]) ^ OFFSET)];
    return counts;
}

template <typename T>
double valueOfCount(std::size_t index) {
    return static_cast<double>(index) + static_cast<double>(std::numeric_limits<T>::min());
}

template <typename T>
ValueRange rangeOfCounts(const std::vector<std::uint64_t>& counts) {
    std::size_t lo = 0;
    while (lo < counts.size() && counts[lo] == 0) ++lo;
    if (lo == counts.size()) return {};
    std::size_t hi = counts.size() - 1;
    while (counts[hi] == 0) --hi;
    return {valueOfCount<T>(lo), valueOfCount<T>(hi)};
}

template <typename T>
void binCounts(const std::vector<std::uint64_t>& counts, ValueRange range,
               std::vector<std::uint64_t>& bins) {
    const double width = range.max - range.min;
    const double scale = width > 0.0 ? static_cast<double>(bins.size()) / width : 0.0;
    const std::size_t last = bins.size() - 1;
    for (std::size_t i = 0; i < counts.size(); ++i) {
        if (counts[i] == 0) continue;
        const double pos = (valueOfCount<T>(i) - range.min) * scale;
        bins[pos <= 0.0 ? 0 : std::min(last, static_cast<std::size_t>(pos))] += counts[i];
    }
}

}  // namespace

double Volume::valueAt(int x, int y, int z) const {
    const std::size_t i = linearIndex(*this, x, y, z);
    switch (type) {
        case ScalarType::UInt8:
            return static_cast<double>(dataAs<std::uint8_t>()[i]);
        case ScalarType::UInt16:
            return static_cast<double>(dataAs<std::uint16_t>()[i]);
        case ScalarType::Int16:
            return static_cast<double>(dataAs<std::int16_t>()[i]);
        case ScalarType::Float32:
            return static_cast<double>(dataAs<float>()[i]);
    }
    return 0.0;
}

void Volume::setValue(int x, int y, int z, double value) {
    const std::size_t i = linearIndex(*this, x, y, z);
    switch (type) {
        case ScalarType::UInt8:
            dataAs<std::uint8_t>()[i] = clampToType<std::uint8_t>(value);
            break;
        case ScalarType::UInt16:
            dataAs<std::uint16_t>()[i] = clampToType<std::uint16_t>(value);
            break;
        case ScalarType::Int16:
            dataAs<std::int16_t>()[i] = clampToType<std::int16_t>(value);
            break;
        case ScalarType::Float32:
            dataAs<float>()[i] = clampToType<float>(value);
            break;
    }
    mRangeValid = false;
}

ValueRange Volume::valueRange() const {
    if (mRangeValid) return mRange;
    const std::size_t n = std::min(voxelCount(), voxels.size() / bytesPerVoxel(type));
    switch (type) {
        case ScalarType::UInt8:
            mRange = rangeOf(dataAs<std::uint8_t>(), n);
            break;
        case ScalarType::UInt16:
            mRange = rangeOf(dataAs<std::uint16_t>(), n);
            break;
        case ScalarType::Int16:
            mRange = rangeOf(dataAs<std::int16_t>(), n);
            break;
        case ScalarType::Float32:
            mRange = rangeOf(dataAs<float>(), n);
            break;
    }
    mRangeValid = true;
    return mRange;
}

template <typename T>
std::vector<std::uint64_t> Volume::integerHistogram(int bins) const {
    const std::size_t n = std::min(voxelCount(), voxels.size() / sizeof(T));
    const std::vector<std::uint64_t> counts = countValues(dataAs<T>(), n);
    if (!mRangeValid) {
        mRange = n == 0 ? ValueRange{} : rangeOfCounts<T>(counts);
        mRangeValid = true;
    }
    std::vector<std::uint64_t> result(static_cast<std::size_t>(bins), 0);
    binCounts<T>(counts, mRange, result);
    return result;
}

std::vector<std::uint64_t> Volume::histogram(int bins) const {
    if (bins <= 0) return {};
    switch (type) {
        case ScalarType::UInt8:
            return integerHistogram<std::uint8_t>(bins);
        case ScalarType::UInt16:
            return integerHistogram<std::uint16_t>(bins);
        case ScalarType::Int16:
            return integerHistogram<std::int16_t>(bins);
        case ScalarType::Float32:
            break;
    }
    std::vector<std::uint64_t> result(static_cast<std::size_t>(bins), 0);
    const std::size_t n = std::min(voxelCount(), voxels.size() / bytesPerVoxel(type));
    accumulate(dataAs<float>(), n, valueRange(), result);
    return result;
}

double Volume::normalised(double value) const {
    const ValueRange range = valueRange();
    const double width = range.max - range.min;
    if (!(width > 0.0)) return 0.0;
    return std::clamp((value - range.min) / width, 0.0, 1.0);
}

}  // namespace obscura
