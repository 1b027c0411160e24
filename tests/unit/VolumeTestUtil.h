#pragma once
// Helpers for the volume loader tests: the shared data directory, a private
// temporary directory per test, and writers for small (broken) files.
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>
#include <ostream>

// Readable gtest failure output for glm vectors.
namespace glm {
template <length_t L, typename T, qualifier Q>
void PrintTo(const vec<L, T, Q>& v, std::ostream* os) {
    *os << "(";
    for (length_t i = 0; i < L; ++i) *os << (i ? ", " : "") << v[i];
    *os << ")";
}
}  // namespace glm

namespace obscura::test {

inline std::filesystem::path dataPath(const std::string& name) {
    return std::filesystem::path(OBSCURA_DATA_DIR) / name;
}

// A fresh directory under the system temp dir, removed with its contents.
class TempDir {
  public:
    TempDir() {
        std::string pattern =
            (std::filesystem::temp_directory_path() / "obscura-voltest-XXXXXX").string();
        char* made = mkdtemp(pattern.data());
        EXPECT_NE(made, nullptr);
        mPath = pattern;
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(mPath, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    std::filesystem::path operator/(const std::string& name) const { return mPath / name; }
    const std::filesystem::path& path() const { return mPath; }

  private:
    std::filesystem::path mPath;
};

inline std::vector<std::uint8_t> readBytes(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void writeBytes(const std::filesystem::path& file, const void* data, std::size_t n) {
    std::ofstream out(file, std::ios::binary);
    out.write(static_cast<const char*>(data), static_cast<std::streamsize>(n));
}

inline void writeBytes(const std::filesystem::path& file, const std::vector<std::uint8_t>& data) {
    writeBytes(file, data.data(), data.size());
}

inline void writeText(const std::filesystem::path& file, std::string_view text) {
    writeBytes(file, text.data(), text.size());
}

inline std::vector<std::uint8_t> gzipBytes(const void* data, std::size_t n) {
    z_stream zs{};
    EXPECT_EQ(deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY), Z_OK);
    std::vector<std::uint8_t> out(deflateBound(&zs, static_cast<uLong>(n)) + 32);
    zs.next_in = static_cast<Bytef*>(const_cast<void*>(data));
    zs.avail_in = static_cast<uInt>(n);
    zs.next_out = out.data();
    zs.avail_out = static_cast<uInt>(out.size());
    EXPECT_EQ(deflate(&zs, Z_FINISH), Z_STREAM_END);
    out.resize(zs.total_out);
    deflateEnd(&zs);
    return out;
}

inline std::vector<std::uint8_t> zlibBytes(const void* data, std::size_t n) {
    uLongf size = compressBound(static_cast<uLong>(n));
    std::vector<std::uint8_t> out(size);
    EXPECT_EQ(
        compress2(out.data(), &size, static_cast<const Bytef*>(data), static_cast<uLong>(n), 6),
        Z_OK);
    out.resize(size);
    return out;
}

template <typename T>
void appendValue(std::vector<std::uint8_t>& out, T value, bool bigEndian = false) {
    std::uint8_t bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    if (bigEndian) std::reverse(bytes, bytes + sizeof(T));
    out.insert(out.end(), bytes, bytes + sizeof(T));
}

// Little-endian baseline TIFF, uncompressed, one strip per page, one sample
// per pixel. sampleFormat: 1 unsigned, 2 signed, 3 float.
inline std::vector<std::uint8_t> makeTiff(std::uint32_t width, std::uint32_t height,
                                          std::uint16_t bits, std::uint16_t sampleFormat,
                                          const std::vector<std::vector<std::uint8_t>>& pages) {
    std::vector<std::uint8_t> out = {'I', 'I', 42, 0};
    appendValue<std::uint32_t>(out, 0);  // first IFD offset, patched below
    std::size_t patch = 4;
    for (const auto& page : pages) {
        const auto dataOffset = static_cast<std::uint32_t>(out.size());
        out.insert(out.end(), page.begin(), page.end());
        if (out.size() % 2) out.push_back(0);
        const auto ifd = static_cast<std::uint32_t>(out.size());
        std::memcpy(out.data() + patch, &ifd, 4);
        struct Entry {
            std::uint16_t tag, type;
            std::uint32_t value;
        };
        const Entry entries[] = {
            {256, 4, width},
            {257, 4, height},
            {258, 3, bits},
            {259, 3, 1},
            {262, 3, 1},
            {273, 4, dataOffset},
            {277, 3, 1},
            {278, 4, height},
            {279, 4, static_cast<std::uint32_t>(page.size())},
            {339, 3, sampleFormat},
        };
        appendValue<std::uint16_t>(out, static_cast<std::uint16_t>(std::size(entries)));
        for (const Entry& e : entries) {
            appendValue<std::uint16_t>(out, e.tag);
            appendValue<std::uint16_t>(out, e.type);
            appendValue<std::uint32_t>(out, 1);
            if (e.type == 3) {
                appendValue<std::uint16_t>(out, static_cast<std::uint16_t>(e.value));
                appendValue<std::uint16_t>(out, 0);
            } else {
                appendValue<std::uint32_t>(out, e.value);
            }
        }
        patch = out.size();
        appendValue<std::uint32_t>(out, 0);  // next IFD
    }
    return out;
}

// Asserts a failed Result whose message names the file and contains `what`.
#define EXPECT_LOAD_ERROR(result, file, what)                                         \
    do {                                                                              \
        const auto& r_ = (result);                                                    \
        ASSERT_FALSE(r_.ok()) << "expected an error for " << (file);                  \
        EXPECT_NE(r_.message().find(std::filesystem::path(file).filename().string()), \
                  std::string::npos)                                                  \
            << r_.message();                                                          \
        EXPECT_NE(r_.message().find(what), std::string::npos) << r_.message();        \
    } while (0)

}  // namespace obscura::test
