#include "volume/LoaderSupport.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <charconv>
#include <system_error>

namespace obscura::loader {

Error LoadContext::error(const std::string& what) const {
    return makeError(std::string(function) + ": " + path.string() + ": " + what);
}

Result<int> checkedDim(const LoadContext& ctx, std::int64_t value, const LoadLimits& limits) {
    if (value <= 0) return ctx.error("invalid dimension " + std::to_string(value));
    if (value > limits.maxDim) {
        return ctx.error("dimension " + std::to_string(value) + " exceeds the limit of " +
                         std::to_string(limits.maxDim) + " (LoadLimits::maxDim)");
    }
    return static_cast<int>(value);
}

Result<std::size_t> checkedPayloadBytes(const LoadContext& ctx, glm::ivec3 dims,
                                        std::size_t bytesPerVoxel, const LoadLimits& limits) {
    std::uint64_t total = bytesPerVoxel;
    for (int axis = 0; axis < 3; ++axis) {
        auto dim = checkedDim(ctx, dims[axis], limits);
        if (!dim) return dim.error();
        if (__builtin_mul_overflow(total, static_cast<std::uint64_t>(*dim), &total)) {
            return ctx.error("volume size overflows 64 bits, exceeds the limit of " +
                             std::to_string(limits.maxBytes) + " bytes");
        }
    }
    if (total > limits.maxBytes || total > static_cast<std::uint64_t>(SIZE_MAX / 2)) {
        return ctx.error("volume " + std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" +
                         std::to_string(dims.z) + " needs " + std::to_string(total) +
                         " bytes, exceeds the limit of " + std::to_string(limits.maxBytes) +
                         " bytes (LoadLimits::maxBytes)");
    }
    return static_cast<std::size_t>(total);
}

Result<std::uint64_t> fileSize(const LoadContext& ctx, const std::filesystem::path& file) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(file, ec);
    if (ec) return ctx.error("cannot open " + file.string() + ": " + ec.message());
    return static_cast<std::uint64_t>(size);
}

Status readFileRange(const LoadContext& ctx, const std::filesystem::path& file,
                     std::uint64_t offset, std::byte* dst, std::size_t n) {
    auto size = fileSize(ctx, file);
    if (!size) return size.error();
    const std::uint64_t have = *size > offset ? *size - offset : 0;
    if (have < n) {
        return ctx.error("truncated: need " + std::to_string(n) + " bytes at offset " +
                         std::to_string(offset) + " of " + file.filename().string() + ", have " +
                         std::to_string(have));
    }
    std::ifstream in(file, std::ios::binary);
    if (!in) return ctx.error("cannot open " + file.string());
    in.seekg(static_cast<std::streamoff>(offset));
    in.read(reinterpret_cast<char*>(dst), static_cast<std::streamsize>(n));
    if (static_cast<std::size_t>(in.gcount()) != n) {
        return ctx.error("read error: got " + std::to_string(in.gcount()) + " of " +
                         std::to_string(n) + " bytes");
    }
    return {};
}

Result<std::string> readWholeFile(const LoadContext& ctx, const std::filesystem::path& file,
                                  std::uint64_t maxBytes) {
    auto size = fileSize(ctx, file);
    if (!size) return size.error();
    if (*size > maxBytes) {
        return ctx.error("file of " + std::to_string(*size) + " bytes exceeds the limit of " +
                         std::to_string(maxBytes) + " bytes");
    }
    std::string text(static_cast<std::size_t>(*size), '\0');
    Status st = readFileRange(ctx, file, 0, reinterpret_cast<std::byte*>(text.data()), text.size());
    if (!st) return st.error();
    return text;
}

HeaderReader::HeaderReader(const std::filesystem::path& file) : mStream(file, std::ios::binary) {}

bool HeaderReader::nextLine(std::string& line) {
    line.clear();
    if (!mStream.is_open()) return false;
    // Character-wise through the (buffered) streambuf: headers are small, and
    // this bounds a "line" in a binary file without newlines.
    std::streambuf* buf = mStream.rdbuf();
    bool any = false;
    while (true) {
        const int c = buf->sbumpc();
        if (c == std::char_traits<char>::eof()) {
            if (!any) return false;
            break;
        }
        any = true;
        ++mOffset;
        if (c == '\n') break;
        if (line.size() >= MAX_LINE) {
            mTooLong = true;
            return false;
        }
        line.push_back(static_cast<char>(c));
    }
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
}

bool isLittleEndianHost() {
    return std::endian::native == std::endian::little;
}

void byteSwapInPlace(std::byte* data, std::size_t elementSize, std::size_t count) {
    if (elementSize <= 1) return;
    for (std::size_t i = 0; i < count; ++i) {
        std::reverse(data + i * elementSize, data + (i + 1) * elementSize);
    }
}

std::string_view trim(std::string_view s) {
    const auto isSpace = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
    while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
    while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
    return s;
}

std::string toLower(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

bool iequals(std::string_view a, std::string_view b) {
    return a.size() == b.size() && toLower(a) == toLower(b);
}

bool startsWith(std::string_view s, std::string_view prefix) {
    return s.size() >= prefix.size() && s.substr(0, prefix.size()) == prefix;
}

bool endsWithNoCase(std::string_view s, std::string_view suffix) {
    return s.size() >= suffix.size() && iequals(s.substr(s.size() - suffix.size()), suffix);
}

std::vector<std::string> splitWords(std::string_view s, std::string_view extraSeparators) {
    std::vector<std::string> words;
    std::string current;
    for (char c : s) {
        const bool sep = std::isspace(static_cast<unsigned char>(c)) != 0 ||
                         extraSeparators.find(c) != std::string_view::npos;
        if (sep) {
            if (!current.empty()) words.push_back(std::move(current));
            current.clear();
        } else {
            current.push_back(c);
        }
    }
    if (!current.empty()) words.push_back(std::move(current));
    return words;
}

std::optional<double> parseDouble(std::string_view s) {
    s = trim(s);
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    if (s.empty()) return std::nullopt;
    double value = 0.0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
    if (ec != std::errc{} || ptr != s.data() + s.size()) {
        // from_chars rejects "nan"/"inf" spellings some writers use; those are not geometry.
        return std::nullopt;
    }
    return value;
}

std::optional<std::int64_t> parseInt(std::string_view s) {
    s = trim(s);
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    if (s.empty()) return std::nullopt;
    std::int64_t value = 0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
    if (ec != std::errc{} || ptr != s.data() + s.size()) return std::nullopt;
    return value;
}

std::optional<std::vector<double>> parseDoubles(std::string_view s, std::size_t count) {
    const auto words = splitWords(s, ",");
    if (words.size() != count) return std::nullopt;
    std::vector<double> values;
    values.reserve(count);
    for (const auto& w : words) {
        auto v = parseDouble(w);
        if (!v) return std::nullopt;
        values.push_back(*v);
    }
    return values;
}

std::string volumeNameFromPath(const std::filesystem::path& path) {
    std::string name = path.filename().string();
    if (name.empty()) name = path.parent_path().filename().string();
    static constexpr std::array<std::string_view, 16> SUFFIXES = {
        ".gz",  ".json", ".raw", ".nii",  ".nrrd", ".nhdr", ".mhd", ".mha",
        ".vtk", ".vti",  ".tif", ".tiff", ".dcm",  ".hdr",  ".img", ".zraw"};
    bool stripped = true;
    while (stripped) {
        stripped = false;
        for (auto suffix : SUFFIXES) {
            if (name.size() > suffix.size() && endsWithNoCase(name, suffix)) {
                name.resize(name.size() - suffix.size());
                stripped = true;
            }
        }
    }
    return name;
}

}  // namespace obscura::loader
