// CRC-32, base64 and the bounds-checked byte reader.
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <zlib.h>

#include "obscura/protocol/Base64.h"
#include "obscura/protocol/ByteReader.h"
#include "obscura/protocol/Crc32.h"

namespace obscura::protocol {
namespace {

std::vector<std::uint8_t> randomBytes(std::size_t n, unsigned seed) {
    std::mt19937 rng(seed);
    std::vector<std::uint8_t> out(n);
    for (auto& b : out) b = static_cast<std::uint8_t>(rng());
    return out;
}

TEST(Crc32, KnownValues) {
    EXPECT_EQ(crc32(std::string_view("123456789")), 0xCBF43926u);
    EXPECT_EQ(crc32(std::string_view("")), 0u);
    EXPECT_EQ(crc32(std::string_view("The quick brown fox jumps over the lazy dog")), 0x414FA339u);
}

TEST(Crc32, MatchesZlib) {
    for (std::size_t n : {1u, 3u, 4u, 255u, 4096u, 100003u}) {
        const auto bytes = randomBytes(n, static_cast<unsigned>(n));
        EXPECT_EQ(crc32(bytes), ::crc32(0L, bytes.data(), static_cast<uInt>(bytes.size()))) << n;
    }
}

TEST(Crc32, IncrementalEqualsOneShot) {
    const auto bytes = randomBytes(1000, 7);
    Crc32 crc;
    for (std::size_t row = 0; row < 10; ++row) crc.update(std::span(bytes).subspan(row * 100, 100));
    EXPECT_EQ(crc.value(), crc32(bytes));
}

std::vector<std::uint8_t> bytesOf(std::string_view s) {
    return {s.begin(), s.end()};
}

TEST(Base64, Rfc4648Vectors) {
    const std::pair<const char*, const char*> vectors[] = {{"", ""},
                                                           {"f", "Zg=="},
                                                           {"fo", "Zm8="},
                                                           {"foo", "Zm9v"},
                                                           {"foob", "Zm9vYg=="},
                                                           {"fooba", "Zm9vYmE="},
                                                           {"foobar", "Zm9vYmFy"}};
    for (const auto& [plain, encoded] : vectors) {
        EXPECT_EQ(base64Encode(bytesOf(plain)), encoded);
        EXPECT_EQ(base64Decode(encoded), bytesOf(plain)) << encoded;
    }
}

TEST(Base64, RejectsNonCanonicalInput) {
    for (const char* bad : {"Zg", "Zg=", "Zg===", "Z===", "Zh==", "Zm9=", "Zm 9", "Zm9v\n", "Zm-v",
                            "Zm_v", "=Zm9", "Zg==Zg=="})
        EXPECT_FALSE(base64Decode(bad)) << bad;
}

TEST(Base64, RoundTripsRandomBytes) {
    for (std::size_t n = 0; n < 64; ++n) {
        const auto bytes = randomBytes(n, static_cast<unsigned>(n + 100));
        EXPECT_EQ(base64Decode(base64Encode(bytes)), bytes) << n;
    }
}

TEST(ByteReader, ReadsLittleEndian) {
    const std::vector<std::uint8_t> b{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};
    ByteReader r(b);
    EXPECT_EQ(r.u8(), 0x01);
    EXPECT_EQ(r.u16(), 0x0302);
    EXPECT_EQ(r.u32(), 0x07060504u);
    EXPECT_EQ(r.u64(), 0x0F0E0D0C0B0A0908ull);
    EXPECT_FALSE(r.failed());
    EXPECT_EQ(r.remaining(), 0u);
}

TEST(ByteReader, FailsOnOverrunAndStaysFailed) {
    const std::vector<std::uint8_t> b{1, 2, 3};
    ByteReader r(b);
    EXPECT_EQ(r.u32(), 0u);
    EXPECT_TRUE(r.failed());
    EXPECT_EQ(r.position(), 0u);
    EXPECT_EQ(r.u8(), 0u);  // would fit, but the reader has failed
    EXPECT_TRUE(r.bytes(1).empty());
}

TEST(ByteReader, BytesAreBoundsChecked) {
    const std::vector<std::uint8_t> b{1, 2, 3};
    ByteReader r(b);
    EXPECT_EQ(r.bytes(2).size(), 2u);
    EXPECT_TRUE(r.bytes(2).empty());
    EXPECT_TRUE(r.failed());
}

TEST(ByteWriter, WritesLittleEndian) {
    ByteWriter w;
    w.u16(0x0102);
    w.u32(0x03040506);
    w.u64(0x0708090A0B0C0D0Eull);
    EXPECT_EQ(w.take(),
              (std::vector<std::uint8_t>{2, 1, 6, 5, 4, 3, 0x0E, 0x0D, 0x0C, 0x0B, 0x0A, 9, 8, 7}));
}

}  // namespace
}  // namespace obscura::protocol
