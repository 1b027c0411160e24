#include <gtest/gtest.h>

#include "obscura/protocol/UploadChunkFrame.h"

namespace obscura::protocol {
namespace {

std::vector<std::uint8_t> sampleFrame() {
    return encodeUploadChunkFrame({9, 3, 100, {1, 2, 3, 4}});
}

TEST(UploadChunkFrame, RejectsTruncatedHeader) {
    const auto bytes = sampleFrame();
    for (std::size_t n = 0; n < UPLOAD_CHUNK_HEADER_SIZE; ++n) {
        auto r = decodeUploadChunkFrame(std::span(bytes.data(), n));
        ASSERT_FALSE(r) << n;
        EXPECT_EQ(r.error().code, ErrorCode::BadValue);
    }
}

TEST(UploadChunkFrame, RejectsWrongMagicAndVersion) {
    auto bytes = sampleFrame();
    bytes[0] = 'X';
    EXPECT_EQ(decodeUploadChunkFrame(bytes).error().field, "magic");
    bytes = sampleFrame();
    bytes[4] = 99;
    auto r = decodeUploadChunkFrame(bytes);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::UnsupportedVersion);
    EXPECT_EQ(r.error().seq, 9u);
}

TEST(UploadChunkFrame, RejectsSizeMismatch) {
    auto bytes = sampleFrame();
    bytes.pop_back();
    EXPECT_EQ(decodeUploadChunkFrame(bytes).error().field, "size");
    bytes.push_back(0);
    bytes.push_back(0);
    EXPECT_EQ(decodeUploadChunkFrame(bytes).error().field, "size");
}

TEST(UploadChunkFrame, RejectsEmptyAndOversizedChunks) {
    EXPECT_EQ(decodeUploadChunkFrame(encodeUploadChunkFrame({1, 1, 0, {}})).error().field, "size");
    Limits limits;
    limits.maxUploadChunkBytes = 3;
    auto r = decodeUploadChunkFrame(sampleFrame(), limits);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::TooLarge);
}

TEST(UploadChunkFrame, RejectsChunkBeyondUploadLimit) {
    Limits limits;
    limits.maxUploadBytes = 102;
    auto r = decodeUploadChunkFrame(sampleFrame(), limits);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().field, "offset");
    auto huge = decodeUploadChunkFrame(encodeUploadChunkFrame({1, 1, ~0ull, {1}}));
    ASSERT_FALSE(huge);
    EXPECT_EQ(huge.error().field, "offset");
}

}  // namespace
}  // namespace obscura::protocol
