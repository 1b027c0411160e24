// The binary frame header: layout, byte order and every refusal.
#include <vector>

#include <gtest/gtest.h>

#include "obscura/protocol/Crc32.h"
#include "obscura/protocol/FrameHeader.h"

namespace obscura::protocol {
namespace {

FrameHeader sampleHeader() {
    FrameHeader h;
    h.frameId = 0x01020304;
    h.inputSeq = 0xA0B0C0D0;
    h.width = 640;
    h.height = 480;
    h.encoding = Encoding::Png;
    h.flags = FRAME_FINAL | FRAME_CHECKSUM | FRAME_SCREENSHOT;
    h.pass = 2;
    h.passCount = 4;
    h.renderUs = 12345;
    h.encodeUs = 678;
    h.checksum = 0xDEADBEEF;
    return h;
}

std::vector<std::uint8_t> frame(const FrameHeader& h, std::size_t payloadBytes) {
    return encodeFrame(h, std::vector<std::uint8_t>(payloadBytes, 0x5A));
}

void put32(std::vector<std::uint8_t>& b, std::size_t offset, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) b[offset + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

ErrorCode codeOf(const Expected<FrameHeader>& r) {
    return r ? ErrorCode::Internal : r.error().code;
}

TEST(FrameHeader, RoundTrips) {
    const auto bytes = frame(sampleHeader(), 100);
    auto decoded = decodeFrame(bytes);
    ASSERT_TRUE(decoded) << decoded.error().message;
    FrameHeader expected = sampleHeader();
    expected.payloadSize = 100;
    EXPECT_EQ(decoded->header, expected);
    EXPECT_EQ(decoded->payload.size(), 100u);
    EXPECT_EQ(decoded->payload.data(), bytes.data() + FRAME_HEADER_SIZE);
}

TEST(FrameHeader, IsLittleEndianAtDocumentedOffsets) {
    const auto b = encodeFrameHeader(sampleHeader());
    ASSERT_EQ(b.size(), 48u);
    EXPECT_EQ((std::vector<std::uint8_t>(b.begin(), b.begin() + 4)),
              (std::vector<std::uint8_t>{'O', 'B', 'S', 'F'}));
    EXPECT_EQ(b[4], PROTOCOL_VERSION);
    EXPECT_EQ(b[5], 0);
    EXPECT_EQ(b[6], 48);
    EXPECT_EQ((std::vector<std::uint8_t>(b.begin() + 8, b.begin() + 12)),
              (std::vector<std::uint8_t>{0x04, 0x03, 0x02, 0x01}));
    EXPECT_EQ(b[12], 0xD0);
    EXPECT_EQ(b[15], 0xA0);
    EXPECT_EQ(b[16] | (b[17] << 8), 640);
    EXPECT_EQ(b[20] | (b[21] << 8), 480);
    EXPECT_EQ(b[24], 2);  // png
    EXPECT_EQ(b[25], FRAME_FINAL | FRAME_CHECKSUM | FRAME_SCREENSHOT);
    EXPECT_EQ(b[26], 2);
    EXPECT_EQ(b[36], 0xEF);
    EXPECT_EQ(b[39], 0xDE);
    EXPECT_EQ(b[44], 4);
    EXPECT_EQ(b[46], 0);
    EXPECT_EQ(b[47], 0);
}

TEST(FrameHeader, RejectsTruncatedHeader) {
    const auto bytes = frame(sampleHeader(), 0);
    for (std::size_t n = 0; n < FRAME_HEADER_SIZE; ++n) {
        auto r = decodeFrameHeader(std::span(bytes.data(), n));
        ASSERT_FALSE(r) << n;
        EXPECT_EQ(r.error().code, ErrorCode::BadValue) << n;
    }
}

TEST(FrameHeader, RejectsWrongMagic) {
    auto bytes = frame(sampleHeader(), 0);
    bytes[3] = 'X';
    auto r = decodeFrameHeader(bytes);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::BadValue);
    EXPECT_EQ(r.error().field, "magic");
}

TEST(FrameHeader, RejectsWrongVersion) {
    for (std::uint8_t version : {std::uint8_t{0}, std::uint8_t{PROTOCOL_VERSION + 1}}) {
        auto bytes = frame(sampleHeader(), 0);
        bytes[4] = version;
        auto r = decodeFrameHeader(bytes);
        ASSERT_FALSE(r);
        EXPECT_EQ(r.error().code, ErrorCode::UnsupportedVersion);
        EXPECT_EQ(r.error().field, "version");
    }
}

TEST(FrameHeader, RejectsHeaderSizeBelowVersionOne) {
    auto bytes = frame(sampleHeader(), 0);
    bytes[6] = 40;
    auto r = decodeFrameHeader(bytes);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().field, "header_size");
}

TEST(FrameHeader, SkipsFieldsAppendedByLaterHeaders) {
    // A header declaring 56 bytes: 8 extra bytes before the payload.
    auto bytes = frame(sampleHeader(), 0);
    bytes[6] = 56;
    put32(bytes, 40, 3);
    bytes.insert(bytes.begin() + 48, 8, 0xEE);
    bytes.insert(bytes.end(), {1, 2, 3});
    auto r = decodeFrame(bytes);
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->header.headerSize, 56);
    EXPECT_EQ(r->header.viewId, 0xEEEE);  // bytes 48-49 are view_id now
    EXPECT_EQ((std::vector<std::uint8_t>(r->payload.begin(), r->payload.end())),
              (std::vector<std::uint8_t>{1, 2, 3}));
    // Truncated inside the declared extension.
    EXPECT_FALSE(decodeFrameHeader(std::span(bytes.data(), 50)));
}

TEST(FrameHeader, ViewIdTravelsInTheFiftyTwoByteHeader) {
    FrameHeader h = sampleHeader();
    h.headerSize = FRAME_HEADER_VIEWS_SIZE;
    h.viewId = 0x0203;
    const auto bytes = frame(h, 5);
    ASSERT_EQ(bytes.size(), 52u + 5u);
    EXPECT_EQ(bytes[6], 52);
    EXPECT_EQ(bytes[48], 0x03);
    EXPECT_EQ(bytes[49], 0x02);
    auto r = decodeFrame(bytes);
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->header.viewId, 0x0203);
    EXPECT_EQ(r->payload.size(), 5u);
    // Truncated between the v1 fields and view_id.
    EXPECT_FALSE(decodeFrameHeader(std::span(bytes.data(), 50)));
}

TEST(FrameHeader, OldLayoutHasNoViewIdAndAnOldDecoderSkipsIt) {
    FrameHeader h = sampleHeader();
    h.viewId = 7;  // ignored: headerSize 48 has no room for it
    EXPECT_EQ(encodeFrameHeader(h).size(), 48u);
    auto r = decodeFrameHeader(encodeFrameHeader(h));
    ASSERT_TRUE(r);
    EXPECT_EQ(r->viewId, 0);
    // A 52-byte header read by the v1 field list: the payload still starts
    // at header_size (what a decoder that predates view_id does).
    h.headerSize = FRAME_HEADER_VIEWS_SIZE;
    const auto bytes = frame(h, 3);
    EXPECT_EQ(bytes[6] | (bytes[7] << 8), 52);
    EXPECT_EQ(bytes.size() - (bytes[6] | (bytes[7] << 8)), 3u);
}

TEST(FrameHeader, RejectsZeroDims) {
    FrameHeader h = sampleHeader();
    h.width = 0;
    EXPECT_EQ(codeOf(decodeFrameHeader(frame(h, 0))), ErrorCode::OutOfRange);
    h = sampleHeader();
    h.height = 0;
    EXPECT_EQ(decodeFrameHeader(frame(h, 0)).error().field, "height");
}

TEST(FrameHeader, RejectsHugeDims) {
    FrameHeader h = sampleHeader();
    h.width = 0xFFFFFFFF;
    EXPECT_EQ(codeOf(decodeFrameHeader(frame(h, 0))), ErrorCode::OutOfRange);
    h.width = 8193;
    EXPECT_EQ(decodeFrameHeader(frame(h, 0)).error().field, "width");
    Limits limits;
    limits.maxPixels = 1000;
    h = sampleHeader();
    EXPECT_EQ(codeOf(decodeFrameHeader(frame(h, 0), limits)), ErrorCode::TooLarge);
}

TEST(FrameHeader, RejectsUnknownEncoding) {
    auto bytes = frame(sampleHeader(), 0);
    bytes[24] = 4;  // 3 is h264
    auto r = decodeFrameHeader(bytes);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().field, "encoding");
}

TEST(FrameHeader, RejectsPayloadSizeMismatch) {
    auto bytes = frame(sampleHeader(), 10);
    bytes.pop_back();
    auto shorter = decodeFrame(bytes);
    ASSERT_FALSE(shorter);
    EXPECT_EQ(shorter.error().field, "payload_size");
    bytes.push_back(0);
    bytes.push_back(0);
    auto longer = decodeFrame(bytes);
    ASSERT_FALSE(longer);
    EXPECT_EQ(longer.error().field, "payload_size");
    // The header alone does not look at the payload.
    EXPECT_TRUE(decodeFrameHeader(bytes));
}

TEST(FrameHeader, RawPayloadMustBeWidthTimesHeightTimesFour) {
    FrameHeader h = sampleHeader();
    h.encoding = Encoding::Raw;
    h.width = 4;
    h.height = 2;
    EXPECT_TRUE(decodeFrame(frame(h, 32)));
    auto r = decodeFrame(frame(h, 31));
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().field, "payload_size");
}

TEST(FrameHeader, RejectsOversizedPayload) {
    auto bytes = frame(sampleHeader(), 0);
    put32(bytes, 40, 0xFFFFFFFF);
    Limits limits;
    limits.maxPixels = 1u << 20;
    auto r = decodeFrameHeader(bytes, limits);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::TooLarge);
    EXPECT_EQ(r.error().field, "payload_size");
}

TEST(FrameHeader, RejectsChecksumOnLossyFrame) {
    FrameHeader h = sampleHeader();
    h.encoding = Encoding::Jpeg;
    auto r = decodeFrameHeader(frame(h, 0));
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().field, "flags");
}

TEST(FrameHeader, RejectsPassBeyondPassCount) {
    FrameHeader h = sampleHeader();
    h.pass = 4;
    EXPECT_EQ(decodeFrameHeader(frame(h, 0)).error().field, "pass");
    h.passCount = 0;  // unknown count: any pass
    EXPECT_TRUE(decodeFrameHeader(frame(h, 0)));
}

TEST(FrameHeader, IgnoresUnknownFlagBitsAndReservedBytes) {
    auto bytes = frame(sampleHeader(), 0);
    bytes[25] |= 0x80;
    bytes[46] = 0x11;
    auto r = decodeFrameHeader(bytes);
    ASSERT_TRUE(r);
    EXPECT_TRUE(r->flags & 0x80);
}

TEST(FrameHeader, ChecksumIsCrc32OfDecodedPixels) {
    std::vector<std::uint8_t> rgba(2 * 2 * 4);
    for (std::size_t i = 0; i < rgba.size(); ++i) rgba[i] = static_cast<std::uint8_t>(i * 17);
    FrameHeader h = sampleHeader();
    h.width = 2;
    h.height = 2;
    h.checksum = crc32(rgba);
    EXPECT_TRUE(checksumMatches(h, rgba));
    rgba[5] ^= 1;
    EXPECT_FALSE(checksumMatches(h, rgba));
    rgba.pop_back();
    EXPECT_FALSE(checksumMatches(h, rgba));
    h.flags = FRAME_FINAL;  // no checksum carried
    EXPECT_TRUE(checksumMatches(h, rgba));
}

}  // namespace
}  // namespace obscura::protocol
