#include "obscura/render/StructureKey.h"

#include <cstdio>
#include <cstring>

#include "obscura/util/Check.h"

namespace obscura {
namespace {

// FNV-1a over the bytes of the scene parts a flag stands for.
class Fnv {
  public:
    template <typename T>
    Fnv& add(const T& value) {
        unsigned char bytes[sizeof(T)];
        std::memcpy(bytes, &value, sizeof(T));
        for (unsigned char b : bytes) mHash = (mHash ^ b) * 1099511628211ull;
        return *this;
    }
    std::uint64_t value() const { return mHash; }

  private:
    std::uint64_t mHash = 1469598103934665603ull;
};

std::string hex(std::uint64_t value) {
    char buffer[17];
    std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(value));
    return buffer;
}

std::string number(double value) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.9g", value);
    return buffer;
}

std::uint64_t cameraHash(const Camera& c) {
    return Fnv()
        .add(c.eye)
        .add(c.target)
        .add(c.up)
        .add(c.fovYDegrees)
        .add(c.orthoHeight)
        .add(c.projection)
        .value();
}

std::uint64_t lightHash(const Light& l) {
    return Fnv().add(l.type).add(l.direction).add(l.position).add(l.color).add(l.intensity).value();
}

constexpr std::string_view VOLUME_SCOPE = "volume/";

}  // namespace

StructureKey::StructureKey(const Scene& scene, std::string_view kind,
                           const StructureDeclaration& declaration, unsigned rewrittenInPlace)
    : mScene(scene),
      mKind(kind),
      mKeyedBy(declaration.invalidatedBy & ~rewrittenInPlace),
      mWidth(scene.viewport.x),
      mHeight(scene.viewport.y),
      mStep(scene.settings.stepVoxels) {
    // A kind with a slash or '=' would make structureKind() misread keys.
    OBSCURA_CHECK(!mKind.empty() && mKind.find_first_of("/=") == std::string::npos);
}

StructureKey& StructureKey::with(std::string_view name, std::string_view value) {
    mValues += "/";
    mValues += name;
    mValues += "=";
    mValues += value;
    mHasValues = true;
    return *this;
}

StructureKey& StructureKey::with(std::string_view name, double value) {
    return with(name, number(value));
}

StructureKey& StructureKey::withHex(std::string_view name, std::uint64_t value) {
    return with(name, hex(value));
}

StructureKey& StructureKey::viewport(int width, int height) {
    mWidth = width;
    mHeight = height;
    return *this;
}

StructureKey& StructureKey::step(double ratio) {
    mStep = ratio;
    return *this;
}

std::string StructureKey::str() const {
    // A structure that depends on parameters but is keyed by none of them
    // would be shared between different parameter values.
    OBSCURA_CHECK(!(mKeyedBy & INVALIDATED_BY_PARAMETERS) || mHasValues);
    std::string key;
    if (mKeyedBy & INVALIDATED_BY_VOLUME) key = volumePrefix(mScene.volumeId);
    key += mKind;
    if (mKeyedBy & INVALIDATED_BY_TRANSFER_FUNCTION)
        key += "/tf/" + hex(mScene.transferFunction.hash());
    if (mKeyedBy & INVALIDATED_BY_LIGHT) key += "/light/" + hex(lightHash(mScene.light));
    if (mKeyedBy & INVALIDATED_BY_CAMERA) key += "/camera/" + hex(cameraHash(mScene.camera));
    if (mKeyedBy & INVALIDATED_BY_VIEWPORT)
        key += "/viewport/" + std::to_string(mWidth) + "x" + std::to_string(mHeight);
    if (mKeyedBy & INVALIDATED_BY_STEP) key += "/step/" + number(mStep);
    return key + mValues;
}

std::string StructureKey::volumePrefix(std::uint64_t volumeId) {
    return std::string(VOLUME_SCOPE) + hex(volumeId) + "/";
}

std::string structureKind(std::string_view key) {
    if (key.starts_with(VOLUME_SCOPE)) {
        key.remove_prefix(VOLUME_SCOPE.size());
        const auto slash = key.find('/');
        if (slash != 16) return "other";
        key.remove_prefix(slash + 1);
    }
    const std::string_view kind = key.substr(0, key.find('/'));
    if (kind.empty() || kind.find('=') != std::string_view::npos) return "other";
    return std::string(kind);
}

}  // namespace obscura
