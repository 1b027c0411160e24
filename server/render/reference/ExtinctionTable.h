#pragma once
// The TF's extinction for secondary (shadow, AO) rays, whose steps differ
// from the primary step the TF table is corrected for: entries are
// sigma(f) * dt0 = -ln(1 - tau_a(f)) (docs/RENDERING.md, optical model), so
// a segment of length h has optical depth entry * h / dt0 whatever h is.
#include <memory>
#include <vector>

#include "obscura/gpu/GlObjects.h"
#include "obscura/render/StructureCache.h"
#include "obscura/render/TransferFunction.h"

namespace obscura {

// An opaque entry (tau_a = 1) has infinite extinction; this cap gives a
// transmittance of e^-64 per reference step, zero in float.
inline constexpr double OPAQUE_OPTICAL_DEPTH = 64.0;

// -ln(1 - alpha), capped at OPAQUE_OPTICAL_DEPTH.
double opticalDepthPerReferenceStep(double alpha);

class ExtinctionTable : public GpuStructure {
  public:
    // TF_TABLE_SIZE entries over f in [0,1], sampled like the TF table.
    static std::shared_ptr<ExtinctionTable> build(const TransferFunction& tf);

    const GlTexture& texture() const { return mTexture; }
    const std::vector<float>& table() const { return mTable; }
    std::size_t memoryBytes() const override { return mTable.size() * sizeof(float); }

  private:
    GlTexture mTexture;
    std::vector<float> mTable;
};

}  // namespace obscura
