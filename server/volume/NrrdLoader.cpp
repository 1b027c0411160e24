// NRRD (teem): attached ".nrrd" and detached ".nhdr" headers, raw, gzip and
// ascii encodings, space directions/origin. http://teem.sourceforge.net/nrrd/format.html
#include <cctype>
#include <cmath>
#include <map>

#include "volume/FormatLoaders.h"
#include "volume/Inflate.h"
#include "volume/LoaderSupport.h"
#include "volume/VoxelDecode.h"

namespace obscura::loader {

namespace {

constexpr std::size_t MAX_HEADER_LINES = 10000;

std::optional<DiskType> nrrdType(std::string_view spelling) {
    static const std::map<std::string, DiskType> TYPES = {
        {"signed char", DiskType::Int8},
        {"int8", DiskType::Int8},
        {"int8_t", DiskType::Int8},
        {"uchar", DiskType::UInt8},
        {"unsigned char", DiskType::UInt8},
        {"uint8", DiskType::UInt8},
        {"uint8_t", DiskType::UInt8},
        {"short", DiskType::Int16},
        {"short int", DiskType::Int16},
        {"signed short", DiskType::Int16},
        {"signed short int", DiskType::Int16},
        {"int16", DiskType::Int16},
        {"int16_t", DiskType::Int16},
        {"ushort", DiskType::UInt16},
        {"unsigned short", DiskType::UInt16},
        {"unsigned short int", DiskType::UInt16},
        {"uint16", DiskType::UInt16},
        {"uint16_t", DiskType::UInt16},
        {"int", DiskType::Int32},
        {"signed int", DiskType::Int32},
        {"int32", DiskType::Int32},
        {"int32_t", DiskType::Int32},
        {"uint", DiskType::UInt32},
        {"unsigned int", DiskType::UInt32},
        {"uint32", DiskType::UInt32},
        {"uint32_t", DiskType::UInt32},
        {"longlong", DiskType::Int64},
        {"long long", DiskType::Int64},
        {"long long int", DiskType::Int64},
        {"signed long long", DiskType::Int64},
        {"signed long long int", DiskType::Int64},
        {"int64", DiskType::Int64},
        {"int64_t", DiskType::Int64},
        {"ulonglong", DiskType::UInt64},
        {"unsigned long long", DiskType::UInt64},
        {"unsigned long long int", DiskType::UInt64},
        {"uint64", DiskType::UInt64},
        {"uint64_t", DiskType::UInt64},
        {"float", DiskType::Float32},
        {"double", DiskType::Float64},
    };
    const auto it = TYPES.find(toLower(trim(spelling)));
    if (it == TYPES.end()) return std::nullopt;
    return it->second;
}

// "(1,0,0) (0,1,0) none" -> one optional vector per axis.
std::optional<std::vector<std::optional<glm::dvec3>>> parseVectors(std::string_view text) {
    std::vector<std::optional<glm::dvec3>> out;
    std::size_t pos = 0;
    const std::string s(text);
    while (pos < s.size()) {
        while (pos < s.size() && std::isspace(static_cast<unsigned char>(s[pos]))) ++pos;
        if (pos >= s.size()) break;
        if (s.compare(pos, 4, "none") == 0) {
            out.emplace_back(std::nullopt);
            pos += 4;
            continue;
        }
        if (s[pos] != '(') return std::nullopt;
        const std::size_t close = s.find(')', pos);
        if (close == std::string::npos) return std::nullopt;
        auto values = parseDoubles(std::string_view(s).substr(pos + 1, close - pos - 1), 3);
        if (!values) return std::nullopt;
        out.emplace_back(glm::dvec3((*values)[0], (*values)[1], (*values)[2]));
        pos = close + 1;
    }
    return out;
}

enum class Encoding { Raw, Gzip, Ascii };

}  // namespace

Result<Volume> loadNrrd(const std::filesystem::path& path, const LoadLimits& limits,
                        bool headerOnly) {
    const LoadContext ctx{"loadNrrd()", path, limits.root};
    HeaderReader reader(path);
    if (!reader.isOpen()) return ctx.error("cannot open file");
    std::string line;
    if (!reader.nextLine(line) || !startsWith(line, "NRRD000")) {
        return ctx.error("not a NRRD file (no NRRD000x magic)");
    }
    std::map<std::string, std::string> fields;
    bool blankSeen = false;
    for (std::size_t n = 0; reader.nextLine(line); ++n) {
        if (n > MAX_HEADER_LINES) return ctx.error("header has too many lines");
        if (trim(line).empty()) {
            blankSeen = true;
            break;
        }
        if (line[0] == '#') continue;
        if (line.find(":=") != std::string::npos) continue;  // key/value pairs: metadata only
        const auto colon = line.find(": ");
        if (colon == std::string::npos) {
            return ctx.error("malformed header line '" + line.substr(0, 80) + "'");
        }
        const std::string key = toLower(trim(std::string_view(line).substr(0, colon)));
        fields[key] = std::string(trim(std::string_view(line).substr(colon + 2)));
        // "data file: LIST" ends the header: file names follow, one per line.
        if ((key == "data file" || key == "datafile") && startsWith(fields[key], "LIST")) break;
    }
    if (reader.tooLong()) return ctx.error("header line too long (binary data without header?)");
    const std::uint64_t dataOffset = reader.offset();
    const auto field = [&](const char* name) -> const std::string* {
        const auto it = fields.find(name);
        return it == fields.end() ? nullptr : &it->second;
    };

    const std::string* typeField = field("type");
    if (!typeField) return ctx.error("missing 'type' field");
    auto type = nrrdType(*typeField);
    if (!type) return ctx.error("unsupported type '" + *typeField + "'");
    const std::string* dimField = field("dimension");
    const auto dimension = dimField ? parseInt(*dimField) : std::nullopt;
    if (!dimension || *dimension < 1 || *dimension > 16) {
        return ctx.error("missing or invalid 'dimension' field");
    }
    const auto axisCount = static_cast<std::size_t>(*dimension);
    const std::string* sizesField = field("sizes");
    if (!sizesField) return ctx.error("missing 'sizes' field");
    const auto sizeWords = splitWords(*sizesField);
    if (sizeWords.size() != axisCount) {
        return ctx.error("'sizes' has " + std::to_string(sizeWords.size()) +
                         " values, dimension is " + std::to_string(axisCount));
    }
    std::vector<std::int64_t> sizes;
    for (const auto& w : sizeWords) {
        auto v = parseInt(w);
        auto d = checkedDim(ctx, v ? *v : -1, limits);
        if (!d) return d.error();
        sizes.push_back(*d);
    }

    std::vector<std::optional<glm::dvec3>> directions;
    if (const std::string* dirs = field("space directions")) {
        auto parsed = parseVectors(*dirs);
        if (!parsed || parsed->size() != axisCount) {
            return ctx.error("malformed 'space directions' (need one vector or none per axis)");
        }
        directions = *parsed;
    }
    std::vector<double> spacings(axisCount, std::nan(""));
    if (const std::string* sp = field("spacings")) {
        const auto words = splitWords(*sp);
        for (std::size_t i = 0; i < words.size() && i < axisCount; ++i) {
            if (auto v = parseDouble(words[i])) spacings[i] = *v;
        }
    }

    // Spatial axes are those with a direction (or all of them without
    // "space directions"); any other axis (vector, time) must be trivial.
    std::vector<std::size_t> spatial;
    for (std::size_t i = 0; i < axisCount; ++i) {
        const bool isSpatial = directions.empty() || directions[i].has_value();
        if (isSpatial) {
            spatial.push_back(i);
        } else if (sizes[i] != 1) {
            return ctx.error("axis " + std::to_string(i) + " has " + std::to_string(sizes[i]) +
                             " non-spatial samples: multi-component/4D data is not supported");
        }
    }
    if (spatial.empty() || spatial.size() > 3) {
        return ctx.error("need 1 to 3 spatial axes, have " + std::to_string(spatial.size()));
    }

    DiskLayout layout;
    layout.type = *type;
    layout.dims = glm::ivec3(1);
    glm::dvec3 spacing(1.0);
    glm::dmat3 direction(1.0);
    for (std::size_t k = 0; k < spatial.size(); ++k) {
        const int a = static_cast<int>(k);
        // Size-1 non-spatial axes do not change the memory layout, so skipping them is safe.
        const std::size_t axis = spatial[k];
        layout.dims[a] = static_cast<int>(sizes[axis]);
        if (!directions.empty()) {
            const glm::dvec3 d = *directions[axis];
            const double len = glm::length(d);
            if (len > 0.0 && std::isfinite(len)) {
                spacing[a] = len;
                direction[a] = d / len;
            }
        } else if (std::isfinite(spacings[axis]) && spacings[axis] != 0.0) {
            spacing[a] = std::abs(spacings[axis]);
        }
    }
    glm::dvec3 origin(0.0);
    if (const std::string* o = field("space origin")) {
        auto parsed = parseVectors(*o);
        if (!parsed || parsed->size() != 1 || !(*parsed)[0]) {
            return ctx.error("malformed 'space origin'");
        }
        origin = *(*parsed)[0];
    }
    // Patient space is LPS; flip axes written in other anatomical conventions.
    const std::string space = toLower(field("space") ? *field("space") : "");
    glm::dvec3 flip(1.0);
    if (startsWith(space, "right-anterior-superior") || startsWith(space, "ras")) {
        flip = {-1.0, -1.0, 1.0};
    } else if (startsWith(space, "left-anterior-superior") || startsWith(space, "las")) {
        flip = {1.0, -1.0, 1.0};
    }
    for (int c = 0; c < 3; ++c) {
        if (!directions.empty()) direction[c] *= flip;
    }
    origin *= flip;

    if (const std::string* e = field("endian")) {
        if (iequals(*e, "big")) {
            layout.bigEndian = true;
        } else if (!iequals(*e, "little")) {
            return ctx.error("invalid endian '" + *e + "'");
        }
    }
    const std::string* encField = field("encoding");
    if (!encField) return ctx.error("missing 'encoding' field");
    const std::string enc = toLower(*encField);
    Encoding encoding;
    if (enc == "raw") {
        encoding = Encoding::Raw;
    } else if (enc == "gzip" || enc == "gz") {
        encoding = Encoding::Gzip;
    } else if (enc == "ascii" || enc == "text" || enc == "txt") {
        encoding = Encoding::Ascii;
    } else if (enc == "bzip2" || enc == "bz2" || enc == "hex" || enc == "zstd") {
        return ctx.error("unsupported encoding '" + *encField + "' (supported: raw, gzip, ascii)");
    } else {
        return ctx.error("unknown encoding '" + *encField + "' (supported: raw, gzip, ascii)");
    }

    std::filesystem::path dataPath = path;
    std::uint64_t offset = dataOffset;
    const std::string* dataFile = field("data file");
    if (!dataFile) dataFile = field("datafile");
    if (dataFile) {
        const auto words = splitWords(*dataFile);
        // "LIST" and "fmt min max step" name many files: not supported, and
        // the names are not echoed (they may point anywhere).
        if (words.size() != 1 || words[0] == "LIST" || words[0].find('%') != std::string::npos) {
            return ctx.error("multi-file 'data file' (LIST or a format string) is not supported");
        }
        auto resolved = resolveDetachedFile(ctx, words[0], limits);
        if (!resolved) return resolved.error();
        dataPath = *resolved;
        offset = 0;
    } else if (!blankSeen) {
        return ctx.error("no data: header has no 'data file' and no blank line before data");
    }

    // "line skip" counts lines of the data file before the payload.
    std::int64_t lineSkip = 0;
    if (const std::string* ls = field("line skip")) lineSkip = parseInt(*ls).value_or(0);
    if (lineSkip > 0) {
        HeaderReader skipper(dataPath);
        for (std::int64_t i = 0; i < lineSkip; ++i) {
            std::string ignored;
            if (!skipper.nextLine(ignored)) return ctx.error("'line skip' runs past the data");
        }
        offset += skipper.offset();
    }
    std::int64_t byteSkip = 0;
    if (const std::string* bs = field("byte skip")) {
        auto v = parseInt(*bs);
        if (!v || *v < -1) return ctx.error("invalid 'byte skip'");
        byteSkip = *v;
    }

    auto payload = checkedPayloadBytes(ctx, layout.dims, diskTypeSize(layout.type), limits);
    if (!payload) return payload.error();
    auto size = fileSize(ctx, dataPath);
    if (!size) return size.error();

    Result<Volume> volume = Error{};
    if (headerOnly) {
        // The geometry the load would give, without reading a voxel.
        volume = Volume();
        volume->dims = layout.dims;
        volume->type = storedTypeFor(layout.type);
    } else if (encoding == Encoding::Raw) {
        if (byteSkip == -1) {
            // -1: the payload is the last bytes of the file.
            if (*size < *payload) {
                return ctx.error("truncated: need " + std::to_string(*payload) + " bytes, have " +
                                 std::to_string(*size));
            }
            offset = *size - *payload;
        } else {
            offset += static_cast<std::uint64_t>(byteSkip);
        }
        volume = decodeVolume(ctx, layout, limits, bytesAfter(*size, offset),
                              [&](std::byte* dst, std::size_t n) {
                                  return readFileRange(ctx, dataPath, offset, dst, n);
                              });
    } else if (encoding == Encoding::Gzip) {
        if (byteSkip < 0) return ctx.error("'byte skip: -1' needs raw encoding");
        const std::uint64_t inflated = maxInflatedBytes(bytesAfter(*size, offset));
        const auto skip = static_cast<std::uint64_t>(byteSkip);
        // Skipped bytes count against what the stream can hold.
        if (Status st = checkPayloadFits(ctx, *payload, bytesAfter(inflated, skip)); !st) {
            return st.error();
        }
        auto stream = InflateStream::open(ctx, dataPath, offset);
        if (!stream) return stream.error();
        Status st = stream->skip(skip);
        if (!st) return st.error();
        volume =
            decodeVolume(ctx, layout, limits, bytesAfter(inflated, skip),
                         [&](std::byte* dst, std::size_t n) { return stream->readExact(dst, n); });
    } else {
        // ASCII: parse numbers from the data; bounded by the voxel count.
        if (bytesAfter(*size, offset) > limits.maxBytes) {
            return ctx.error("ascii data exceeds the limit of " + std::to_string(limits.maxBytes) +
                             " bytes");
        }
        volume = decodeAsciiVolume(ctx, dataPath, offset, layout.dims, layout.type, limits);
    }
    if (!volume) return volume;
    Volume& v = volume.value();
    v.spacing = spacing;
    v.origin = origin;
    v.direction = direction;
    v.name = volumeNameFromPath(path);
    return volume;
}

}  // namespace obscura::loader
