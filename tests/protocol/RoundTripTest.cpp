// encode -> decode -> equal, for every sample of every message, both
// directions; and every variant alternative has a sample.
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "ProtocolSamples.h"
#include "obscura/protocol/ClientCodec.h"
#include "obscura/protocol/ServerCodec.h"
#include "obscura/protocol/UploadChunkFrame.h"

namespace obscura::protocol {
namespace {

TEST(ClientMessageRoundTrip, EverySampleSurvivesEncodeDecode) {
    for (const ClientMessage& message : test::clientSamples()) {
        const std::string text = encodeClientMessage(message);
        auto decoded = decodeClientMessage(text);
        ASSERT_TRUE(decoded) << text << "\n-> " << toString(decoded.error().code) << " "
                             << decoded.error().field << ": " << decoded.error().message;
        EXPECT_TRUE(decoded->message == message) << text;
        EXPECT_TRUE(decoded->unknownFields.empty()) << text;
        EXPECT_EQ(encodeClientMessage(decoded->message), text);
    }
}

TEST(ServerMessageRoundTrip, EverySampleSurvivesEncodeDecode) {
    for (const ServerMessage& message : test::serverSamples()) {
        const std::string text = encodeServerMessage(message);
        auto decoded = decodeServerMessage(text);
        ASSERT_TRUE(decoded) << text << "\n-> " << toString(decoded.error().code) << " "
                             << decoded.error().field << ": " << decoded.error().message;
        EXPECT_TRUE(decoded->message == message) << text;
        EXPECT_TRUE(decoded->unknownFields.empty()) << text;
        EXPECT_EQ(encodeServerMessage(decoded->message), text);
    }
}

TEST(ClientMessageRoundTrip, SamplesCoverEveryMessageType) {
    std::set<std::string_view> covered;
    for (const ClientMessage& m : test::clientSamples()) covered.insert(typeOf(m));
    for (std::string_view type : clientMessageTypes()) EXPECT_TRUE(covered.count(type)) << type;
}

TEST(ServerMessageRoundTrip, SamplesCoverEveryMessageType) {
    std::set<std::string_view> covered;
    for (const ServerMessage& m : test::serverSamples()) covered.insert(typeOf(m));
    for (std::string_view type : serverMessageTypes()) EXPECT_TRUE(covered.count(type)) << type;
}

TEST(ClientMessageRoundTrip, DefaultConstructedMessagesSurvive) {
    // Defaults must themselves be valid, except where a field has no sensible
    // default (names, ids, tokens, the transfer function's points).
    const ClientMessage defaults[] = {Hello{},       ListDatasets{}, SetCamera{},    SetLight{},
                                      SetViewport{}, SetQuality{},   RequestStill{}, Screenshot{},
                                      Pick{},        GetStats{},     FrameAck{},     CancelTask{},
                                      ClientBye{},   SetOverlays{}};
    for (const ClientMessage& message : defaults) {
        auto decoded = decodeClientMessage(encodeClientMessage(message));
        ASSERT_TRUE(decoded) << typeOf(message) << ": " << decoded.error().message;
        EXPECT_TRUE(decoded->message == message) << typeOf(message);
    }
}

TEST(ClientMessageRoundTrip, LargeIntegersKeepTheirValue) {
    UploadBegin begin{0xFFFFFFFFu, "n", "f.raw", Limits{}.maxUploadBytes, std::string(64, 'a')};
    auto decoded = decodeClientMessage(encodeClientMessage(begin));
    ASSERT_TRUE(decoded);
    EXPECT_EQ(std::get<UploadBegin>(decoded->message).seq, 0xFFFFFFFFu);
    EXPECT_EQ(std::get<UploadBegin>(decoded->message).totalSize, Limits{}.maxUploadBytes);
}

TEST(UploadChunkFrame, RoundTripsAndMatchesJsonForm) {
    // An offset above 2^32 checks the 64-bit field end to end.
    Limits limits;
    limits.maxUploadBytes = 1ull << 40;
    const UploadChunk chunk{42, 7, (1ull << 32) + 5, {1, 2, 3, 4, 5, 6, 7}};
    const auto bytes = encodeUploadChunkFrame(chunk);
    ASSERT_EQ(bytes.size(), UPLOAD_CHUNK_HEADER_SIZE + chunk.data.size());
    auto decoded = decodeUploadChunkFrame(bytes, limits);
    ASSERT_TRUE(decoded) << decoded.error().message;
    EXPECT_EQ(*decoded, chunk);
    auto viaJson = decodeClientMessage(encodeClientMessage(chunk), limits);
    ASSERT_TRUE(viaJson);
    EXPECT_EQ(std::get<UploadChunk>(viaJson->message), chunk);
}

}  // namespace
}  // namespace obscura::protocol
