#pragma once
// The one builder of StructureCache keys. A key's segments follow the
// INVALIDATED_BY flags the structure's declaration states (RenderMethod.h),
// so a change the declaration names always keys a new entry, and every
// structure that depends on the volume lives under the volume's prefix
// (closing the volume erases them all with one eraseWithPrefix):
//
//   [volume/<id>/]<kind>[/tf/<hash>][/light/<hash>][/camera/<hash>]
//       [/viewport/<w>x<h>][/step/<ratio>][/<name>=<value>...]
//
// `kind` names what the structure is ("gradient", "lightvol", ...): the cache
// reports resident bytes per kind (StructureCache::bytesByKind).
#include <cstdint>
#include <string>
#include <string_view>

#include "obscura/render/RenderMethod.h"
#include "obscura/render/Scene.h"

namespace obscura {

// For scratch buffers rewritten by every frame: only their size keys them.
constexpr unsigned REWRITTEN_EACH_FRAME = ~static_cast<unsigned>(INVALIDATED_BY_VIEWPORT);

class StructureKey {
  public:
    // `rewrittenInPlace`: the declared flags whose change rewrites the one
    // cached entry instead of keying another (per-frame scratch buffers;
    // lightvol's volume, which keeps a hash of its inputs).
    StructureKey(const Scene& scene, std::string_view kind, const StructureDeclaration& declaration,
                 unsigned rewrittenInPlace = 0);

    // A value that keys the structure besides the scene's flagged parts: a
    // method parameter (required when INVALIDATED_BY_PARAMETERS keys it), or
    // an input no flag covers (meshes, labels).
    StructureKey& with(std::string_view name, std::string_view value);
    StructureKey& with(std::string_view name, double value);
    StructureKey& withHex(std::string_view name, std::uint64_t value);
    // The size of the target when it is not the scene's viewport.
    StructureKey& viewport(int width, int height);
    // The step ratio the structure was built for when it is not the scene's.
    StructureKey& step(double ratio);

    // The key; checks that a key flagged by parameters names at least one.
    std::string str() const;
    unsigned keyedBy() const { return mKeyedBy; }

    // "volume/<16 hex digits>/": the prefix of every structure of a volume.
    static std::string volumePrefix(std::uint64_t volumeId);

  private:
    const Scene& mScene;
    std::string mKind;
    unsigned mKeyedBy;
    int mWidth;
    int mHeight;
    double mStep;
    std::string mValues;
    bool mHasValues = false;
};

// The kind segment of a key StructureKey built; "other" for any other key.
std::string structureKind(std::string_view key);

}  // namespace obscura
