// Headerless raw arrays. The layout comes from a JSON sidecar
// ("file.raw.json") or from the name: "name_WxHxD_type[_be].raw[.gz]".
#include <nlohmann/json.hpp>

#include <regex>

#include "volume/FormatLoaders.h"
#include "volume/Inflate.h"
#include "volume/LoaderSupport.h"
#include "volume/VoxelDecode.h"

namespace obscura::loader {

namespace {

struct RawLayout {
    DiskLayout disk;
    glm::dvec3 spacing{1.0};
    glm::dvec3 origin{0.0};
    glm::dmat3 direction{1.0};
    std::uint64_t headerBytes = 0;
    std::string modality;
};

std::filesystem::path withoutGz(const std::filesystem::path& path) {
    if (endsWithNoCase(path.filename().string(), ".gz")) return path.parent_path() / path.stem();
    return path;
}

// The sidecar is a second file: looked for only where LoadLimits allows
// detached files, and only inside its root.
Result<std::optional<std::filesystem::path>> findSidecar(const LoadContext& ctx,
                                                         const std::filesystem::path& path,
                                                         const LoadLimits& limits) {
    if (limits.detachedData == DetachedData::Refused) return std::optional<std::filesystem::path>();
    for (const auto& candidate : {std::filesystem::path(path.string() + ".json"),
                                  std::filesystem::path(withoutGz(path).string() + ".json")}) {
        std::error_code ec;
        if (!std::filesystem::is_symlink(candidate, ec) &&
            !std::filesystem::is_regular_file(candidate, ec)) {
            continue;
        }
        auto resolved = resolveDetachedFile(ctx, candidate.filename().string(), limits);
        if (!resolved) return resolved.error();
        return std::optional<std::filesystem::path>(*resolved);
    }
    return std::optional<std::filesystem::path>();
}

Result<glm::dvec3> jsonVec3(const LoadContext& ctx, const nlohmann::json& j, const char* key) {
    const auto& v = j.at(key);
    if (!v.is_array() || v.size() != 3)
        return ctx.error(std::string("sidecar: '") + key + "' must be an array of 3 numbers");
    glm::dvec3 out;
    for (int i = 0; i < 3; ++i) {
        if (!v[static_cast<std::size_t>(i)].is_number()) {
            return ctx.error(std::string("sidecar: '") + key + "' must hold numbers");
        }
        out[i] = v[static_cast<std::size_t>(i)].get<double>();
    }
    return out;
}

Result<RawLayout> layoutFromSidecar(const LoadContext& ctx, const std::filesystem::path& sidecar,
                                    const LoadLimits& limits) {
    auto text = readWholeFile(ctx, sidecar, 1 << 20);
    if (!text) return text.error();
    const nlohmann::json j = nlohmann::json::parse(*text, nullptr, false);
    const std::string where = "sidecar " + sidecar.filename().string() + ": ";
    if (j.is_discarded() || !j.is_object()) return ctx.error(where + "not valid JSON");
    RawLayout layout;
    const char* dimsKey = j.contains("dims")         ? "dims"
                          : j.contains("dimensions") ? "dimensions"
                                                     : nullptr;
    if (!dimsKey) return ctx.error(where + "missing 'dims'");
    const auto& dims = j.at(dimsKey);
    if (!dims.is_array() || dims.size() < 1 || dims.size() > 3) {
        return ctx.error(where + "'dims' must be an array of 1 to 3 integers");
    }
    layout.disk.dims = glm::ivec3(1);
    for (std::size_t i = 0; i < dims.size(); ++i) {
        if (!dims[i].is_number_integer()) return ctx.error(where + "'dims' must hold integers");
        auto d = checkedDim(ctx, dims[i].get<std::int64_t>(), limits);
        if (!d) return d.error();
        layout.disk.dims[static_cast<int>(i)] = *d;
    }
    const char* typeKey = j.contains("type")         ? "type"
                          : j.contains("scalarType") ? "scalarType"
                                                     : nullptr;
    if (!typeKey || !j.at(typeKey).is_string()) return ctx.error(where + "missing 'type'");
    const auto typeName = j.at(typeKey).get<std::string>();
    auto type = diskTypeFromName(typeName);
    if (!type) return ctx.error(where + "unknown type '" + typeName + "'");
    layout.disk.type = *type;
    if (j.contains("endian")) {
        const auto e = j.at("endian").is_string() ? toLower(j.at("endian").get<std::string>()) : "";
        if (e == "big" || e == "be") {
            layout.disk.bigEndian = true;
        } else if (e != "little" && e != "le") {
            return ctx.error(where + "'endian' must be \"little\" or \"big\"");
        }
    }
    if (j.contains("spacing")) {
        auto s = jsonVec3(ctx, j, "spacing");
        if (!s) return s.error();
        layout.spacing = *s;
    }
    if (j.contains("origin")) {
        auto o = jsonVec3(ctx, j, "origin");
        if (!o) return o.error();
        layout.origin = *o;
    }
    for (const char* key : {"headerBytes", "offset"}) {
        if (!j.contains(key)) continue;
        if (!j.at(key).is_number_unsigned()) {
            return ctx.error(where + "'" + key + "' must be a non-negative integer");
        }
        layout.headerBytes = j.at(key).get<std::uint64_t>();
    }
    if (j.contains("modality") && j.at("modality").is_string()) {
        layout.modality = j.at("modality").get<std::string>();
    }
    return layout;
}

Result<RawLayout> layoutFromName(const LoadContext& ctx, const std::filesystem::path& path,
                                 const LoadLimits& limits) {
    const std::string name = volumeNameFromPath(path);
    static const std::regex DIMS_RE(R"((\d+)[xX](\d+)(?:[xX](\d+))?)");
    std::smatch m;
    const std::string usage =
        " (expected name_WxHxD_type.raw[.gz] with type uint8/uint16/int16/float32, or a "
        "sidecar " +
        withoutGz(path).filename().string() + ".json)";
    if (!std::regex_search(name, m, DIMS_RE)) return ctx.error("no dimensions in the name" + usage);
    RawLayout layout;
    layout.disk.dims = glm::ivec3(1);
    for (int i = 0; i < 3; ++i) {
        if (!m[i + 1].matched) continue;
        // Digits only, but possibly more than fit: parseInt fails on overflow.
        auto v = parseInt(m[i + 1].str());
        auto d = checkedDim(ctx, v ? *v : std::numeric_limits<std::int64_t>::max(), limits);
        if (!d) return d.error();
        layout.disk.dims[i] = *d;
    }
    bool haveType = false;
    for (const auto& token : splitWords(name, "_-.")) {
        const std::string t = toLower(token);
        if (auto type = diskTypeFromName(t); type && t != "char" && t != "byte" && t != "int") {
            layout.disk.type = *type;
            haveType = true;
        } else if (t == "be" || t == "bigendian" || t == "msb") {
            layout.disk.bigEndian = true;
        } else if (t == "le" || t == "littleendian" || t == "lsb") {
            layout.disk.bigEndian = false;
        }
    }
    if (!haveType) return ctx.error("no voxel type in the name" + usage);
    return layout;
}

}  // namespace

Result<Volume> loadRaw(const std::filesystem::path& path, const LoadLimits& limits,
                       bool headerOnly) {
    const LoadContext ctx{"loadRaw()", path, limits.root};
    auto size = fileSize(ctx, path);
    if (!size) return size.error();

    const auto sidecar = findSidecar(ctx, path, limits);
    if (!sidecar) return sidecar.error();
    auto layout =
        *sidecar ? layoutFromSidecar(ctx, **sidecar, limits) : layoutFromName(ctx, path, limits);
    if (!layout) return layout.error();
    const RawLayout& l = layout.value();
    auto payload = checkedPayloadBytes(ctx, l.disk.dims, diskTypeSize(l.disk.type), limits);
    if (!payload) return payload.error();

    Result<Volume> volume = Error{};
    if (headerOnly) {
        // The geometry the load would give, without reading a voxel (a
        // gzip file's size is checked only when it is inflated).
        if (!hasGzipMagic(path) && *size != l.headerBytes + *payload)
            return ctx.error("file has " + std::to_string(*size) + " bytes, the layout needs " +
                             std::to_string(l.headerBytes + *payload));
        volume = Volume();
        volume->dims = l.disk.dims;
        volume->type = storedTypeFor(l.disk.type);
    } else if (hasGzipMagic(path)) {
        auto stream = InflateStream::open(ctx, path, 0);
        if (!stream) return stream.error();
        const std::uint64_t canHold = bytesAfter(maxInflatedBytes(*size), l.headerBytes);
        if (Status st = checkPayloadFits(ctx, *payload, canHold); !st) return st.error();
        Status st = stream->skip(l.headerBytes);
        if (!st) return st.error();
        volume = decodeVolume(ctx, l.disk, limits, canHold, [&](std::byte* dst, std::size_t n) {
            return stream->readExact(dst, n);
        });
        if (!volume) return volume;
        std::byte extra{};
        auto more = stream->readSome(&extra, 1);
        if (!more) return more.error();
        if (*more != 0) {
            return ctx.error("decompressed data is larger than " + std::to_string(*payload) +
                             " bytes: the dims or type in the name do not match the file");
        }
    } else {
        if (*size != l.headerBytes + *payload) {
            return ctx.error("file has " + std::to_string(*size) + " bytes but " +
                             std::to_string(l.disk.dims.x) + "x" + std::to_string(l.disk.dims.y) +
                             "x" + std::to_string(l.disk.dims.z) + " " + diskTypeName(l.disk.type) +
                             " needs " + std::to_string(l.headerBytes + *payload) +
                             (*size < l.headerBytes + *payload ? " (truncated)" : ""));
        }
        volume = decodeVolume(ctx, l.disk, limits, bytesAfter(*size, l.headerBytes),
                              [&](std::byte* dst, std::size_t n) {
                                  return readFileRange(ctx, path, l.headerBytes, dst, n);
                              });
        if (!volume) return volume;
    }
    Volume& v = volume.value();
    v.spacing = l.spacing;
    v.origin = l.origin;
    v.direction = l.direction;
    v.modality = l.modality;
    v.name = volumeNameFromPath(path);
    return volume;
}

}  // namespace obscura::loader
