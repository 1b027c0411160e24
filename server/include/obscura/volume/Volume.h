#pragma once
// The in-memory volume: voxels in their stored scalar type plus the geometry
// that places them in patient/world space.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace obscura {

enum class ScalarType : std::uint8_t { UInt8, UInt16, Int16, Float32 };

std::size_t bytesPerVoxel(ScalarType type);
const char* scalarTypeName(ScalarType type);

struct ValueRange {
    double min = 0.0;
    double max = 0.0;
};

class Volume {
  public:
    Volume() = default;
    // Allocates zeroed voxels. dims must be positive.
    Volume(glm::ivec3 dims, ScalarType type);

    glm::ivec3 dims{0};         // x varies fastest
    glm::dvec3 spacing{1.0};    // mm per voxel along each index axis
    glm::dvec3 origin{0.0};     // patient-space position of voxel (0,0,0), mm
    glm::dmat3 direction{1.0};  // columns: patient-space directions of the index axes
    ScalarType type = ScalarType::UInt8;
    std::string name;               // short name for UIs and logs
    std::string modality;           // "CT", "MR", "US", "synthetic", "" if unknown
    std::vector<std::byte> voxels;  // native byte order, dims.x*dims.y*dims.z voxels

    std::size_t voxelCount() const;
    std::size_t byteSize() const { return voxels.size(); }

    // Stored value at an index (no bounds check beyond OBSCURA_CHECK in debug).
    double valueAt(int x, int y, int z) const;
    void setValue(int x, int y, int z, double value);  // clamps to the type's range

    template <typename T>
    T* dataAs() {
        return reinterpret_cast<T*>(voxels.data());
    }
    template <typename T>
    const T* dataAs() const {
        return reinterpret_cast<const T*>(voxels.data());
    }

    // Min and max stored value after rescale (computed on demand, cached).
    ValueRange valueRange() const;
    // Histogram of `bins` bins over valueRange().
    std::vector<std::uint64_t> histogram(int bins) const;
    // Normalised value in [0,1] over valueRange() (docs/methods/baselines.md notation f(x)).
    double normalised(double value) const;

    // Invalidate cached range after editing voxels directly.
    void invalidateCache() { mRangeValid = false; }

  private:
    template <typename T>
    std::vector<std::uint64_t> integerHistogram(int bins) const;

    mutable bool mRangeValid = false;
    mutable ValueRange mRange;
};

}  // namespace obscura
