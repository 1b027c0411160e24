// The client side: decoding what a server sends, including tolerance of
// values a newer server may add.
#include <string>

#include <gtest/gtest.h>

#include "DecoderTestSupport.h"

namespace obscura::protocol {
namespace {

using test::serverError;
using E = ErrorCode;

ServerMessage serverOk(std::string_view text, std::vector<std::string>* unknown = nullptr) {
    auto result = decodeServerMessage(text);
    if (!result) {
        ADD_FAILURE() << "refused: " << text << " -> " << result.error().field << ": "
                      << result.error().message;
        return ServerBye{};
    }
    if (unknown) *unknown = result->unknownFields;
    return result->message;
}

std::string welcome(const std::string& capabilities) {
    return R"({"type":"welcome","seq":1,"protocol_version":1,"session_id":"s","capabilities":)" +
           capabilities + "}";
}

TEST(ServerMessageDecoder, WelcomeDefaultsLimitsAndEncodings) {
    const auto m = std::get<Welcome>(serverOk(welcome(R"({"methods":[]})")));
    EXPECT_EQ(m.capabilities.limits, Limits{});
    EXPECT_TRUE(m.capabilities.encodings.empty());
    EXPECT_FALSE(m.authRequired);
}

TEST(ServerMessageDecoder, WelcomeTakesPartialLimits) {
    const auto m = std::get<Welcome>(
        serverOk(welcome(R"({"methods":[],"limits":{"max_viewport":2048,"max_pixels":4194304}})")));
    Limits expected;
    expected.maxViewport = 2048;
    expected.maxPixels = 4194304;
    EXPECT_EQ(m.capabilities.limits, expected);
}

TEST(ServerMessageDecoder, WelcomeSkipsUnknownEncodings) {
    std::vector<std::string> unknown;
    const auto m = std::get<Welcome>(
        serverOk(welcome(R"({"methods":[],"encodings":["jpeg","webp","png"]})"), &unknown));
    EXPECT_EQ(m.capabilities.encodings, (std::vector<Encoding>{Encoding::Jpeg, Encoding::Png}));
    EXPECT_EQ(unknown, (std::vector<std::string>{"capabilities.encodings[1]"}));
}

TEST(ServerMessageDecoder, WelcomeKeepsMethodsOpaque) {
    std::vector<std::string> unknown;
    const auto m = std::get<Welcome>(serverOk(
        welcome(R"({"methods":[{"name":"ea","parameters":[],"future":{"x":1}}]})"), &unknown));
    EXPECT_EQ(m.capabilities.methods[0]["future"]["x"], 1);
    EXPECT_TRUE(unknown.empty());
}

TEST(ServerMessageDecoder, RejectsBadWelcome) {
    EXPECT_SERVER_REFUSED(R"({"type":"welcome","seq":1,"protocol_version":1,"session_id":"s"})",
                          E::MissingField, "capabilities");
    EXPECT_SERVER_REFUSED(welcome(R"({})"), E::MissingField, "capabilities.methods");
    EXPECT_SERVER_REFUSED(welcome(R"({"methods":{}})"), E::BadValue, "capabilities.methods");
    EXPECT_SERVER_REFUSED(welcome(R"({"methods":[{"parameters":[]}]})"), E::MissingField,
                          "capabilities.methods[0].name");
    EXPECT_SERVER_REFUSED(welcome(R"({"methods":[{"name":"a","parameters":{}}]})"), E::BadValue,
                          "capabilities.methods[0].parameters");
    EXPECT_SERVER_REFUSED(welcome(R"({"methods":[],"limits":{"max_viewport":0}})"), E::OutOfRange,
                          "capabilities.limits.max_viewport");
    EXPECT_SERVER_REFUSED(welcome(R"({"methods":[],"encodings":[1]})"), E::BadValue,
                          "capabilities.encodings[0]");
    EXPECT_SERVER_REFUSED(
        R"({"type":"welcome","seq":1,"protocol_version":0,"session_id":"s","capabilities":{"methods":[]}})",
        E::OutOfRange, "protocol_version");
}

TEST(ServerMessageDecoder, UnknownErrorCodeBecomesInternal) {
    std::vector<std::string> unknown;
    const auto m = std::get<ErrorMessage>(
        serverOk(R"({"type":"error","code":"gpu_on_fire","message":"hot"})", &unknown));
    EXPECT_EQ(m.code, E::Internal);
    EXPECT_EQ(m.message, "hot");
    EXPECT_FALSE(m.seq.has_value());
    EXPECT_EQ(unknown, (std::vector<std::string>{"code"}));
}

TEST(ServerMessageDecoder, DecodesEveryErrorCode) {
    for (ErrorCode code : allErrorCodes()) {
        const auto m = std::get<ErrorMessage>(
            serverOk(R"({"type":"error","seq":3,"code":")" + std::string(toString(code)) + "\"}"));
        EXPECT_EQ(m.code, code);
        EXPECT_EQ(m.seq, 3u);
    }
}

TEST(ServerMessageDecoder, RejectsErrorWithoutCode) {
    EXPECT_SERVER_REFUSED(R"({"type":"error","message":"x"})", E::MissingField, "code");
}

std::string datasets(const std::string& entry) {
    return R"({"type":"datasets","seq":2,"datasets":[)" + entry + "]}";
}

TEST(ServerMessageDecoder, DatasetDefaults) {
    const auto m =
        std::get<Datasets>(serverOk(datasets(R"({"id":"a","dims":[1,2,3],"type":"uint8"})")));
    ASSERT_EQ(m.datasets.size(), 1u);
    EXPECT_EQ(m.datasets[0].spacing, (Vec3{1, 1, 1}));
    EXPECT_EQ(m.datasets[0].modality, "");
    EXPECT_FALSE(m.datasets[0].valueRange.has_value());
}

TEST(ServerMessageDecoder, RejectsBadDatasetEntries) {
    EXPECT_SERVER_REFUSED(datasets(R"({"id":"a","dims":[1,0,3],"type":"uint8"})"), E::OutOfRange,
                          "datasets[0].dims[1]");
    EXPECT_SERVER_REFUSED(datasets(R"({"id":"a","dims":[1,2],"type":"uint8"})"), E::BadValue,
                          "datasets[0].dims");
    EXPECT_SERVER_REFUSED(datasets(R"({"dims":[1,2,3],"type":"uint8"})"), E::MissingField,
                          "datasets[0].id");
    EXPECT_SERVER_REFUSED(datasets(R"({"id":"a","dims":[1,2,3],"type":"uint8","spacing":[1,0,1]})"),
                          E::OutOfRange, "datasets[0].spacing[1]");
    EXPECT_SERVER_REFUSED(
        datasets(R"({"id":"a","dims":[1,2,3],"type":"uint8","value_range":[5,1]})"), E::BadValue,
        "datasets[0].value_range");
    EXPECT_SERVER_REFUSED(R"({"type":"datasets","seq":2})", E::MissingField, "datasets");
}

TEST(ServerMessageDecoder, DatasetHistogram) {
    const auto m = std::get<Datasets>(serverOk(datasets(
        R"({"id":"a","dims":[1,2,3],"type":"uint8","histogram":{"bins":[3,0,4],"value_range":[0,255]}})")));
    ASSERT_TRUE(m.datasets[0].histogram.has_value());
    EXPECT_EQ(m.datasets[0].histogram->bins, (std::vector<std::uint64_t>{3, 0, 4}));
    EXPECT_EQ(m.datasets[0].histogram->valueRange, (std::array<double, 2>{0, 255}));
    EXPECT_SERVER_REFUSED(
        datasets(
            R"({"id":"a","dims":[1,2,3],"type":"uint8","histogram":{"bins":[],"value_range":[0,1]}})"),
        E::BadValue, "datasets[0].histogram.bins");
    EXPECT_SERVER_REFUSED(
        datasets(
            R"({"id":"a","dims":[1,2,3],"type":"uint8","histogram":{"bins":[1,-2],"value_range":[0,1]}})"),
        E::OutOfRange, "datasets[0].histogram.bins[1]");
    EXPECT_SERVER_REFUSED(
        datasets(
            R"({"id":"a","dims":[1,2,3],"type":"uint8","histogram":{"bins":[1],"value_range":[2,1]}})"),
        E::BadValue, "datasets[0].histogram.value_range");
    EXPECT_SERVER_REFUSED(
        datasets(R"({"id":"a","dims":[1,2,3],"type":"uint8","histogram":{"bins":[1]}})"),
        E::MissingField, "datasets[0].histogram.value_range");
}

TEST(ServerMessageDecoder, RejectsBadProgress) {
    EXPECT_SERVER_REFUSED(R"({"type":"progress","task_id":1,"fraction":1.5})", E::OutOfRange,
                          "fraction");
    EXPECT_SERVER_REFUSED(R"({"type":"progress","task_id":1})", E::MissingField, "fraction");
    EXPECT_FALSE(std::get<Progress>(serverOk(R"({"type":"progress","task_id":1,"fraction":0})"))
                     .seq.has_value());
}

TEST(ServerMessageDecoder, PickResultNeedsPositionOnlyOnHit) {
    EXPECT_FALSE(
        std::get<PickResult>(serverOk(R"({"type":"pick_result","seq":1,"hit":false})")).hit);
    EXPECT_SERVER_REFUSED(R"({"type":"pick_result","seq":1,"hit":true})", E::MissingField,
                          "position");
    EXPECT_SERVER_REFUSED(
        R"({"type":"pick_result","seq":1,"hit":true,"position":[0,0,0],"voxel":[1,-1,0],"value":0})",
        E::OutOfRange, "voxel[1]");
}

TEST(ServerMessageDecoder, StatsCountersAreOptional) {
    const auto m = std::get<Stats>(serverOk(R"({"type":"stats","seq":4,"fps":30})"));
    EXPECT_EQ(m.fps, 30.0);
    EXPECT_EQ(m.framesSent, 0u);
}

TEST(ServerMessageDecoder, RejectsRepliesWithoutSeq) {
    EXPECT_SERVER_REFUSED(R"({"type":"auth_ok"})", E::MissingField, "seq");
    EXPECT_SERVER_REFUSED(R"({"type":"stats"})", E::MissingField, "seq");
}

TEST(ServerMessageDecoder, ByeHasNoSeq) {
    std::vector<std::string> unknown;
    EXPECT_EQ(
        std::get<ServerBye>(serverOk(R"({"type":"bye","reason":"shutdown","seq":4})", &unknown))
            .reason,
        "shutdown");
    EXPECT_EQ(unknown, (std::vector<std::string>{"seq"}));
}

TEST(ServerMessageDecoder, RejectsUnknownAndClientTypes) {
    EXPECT_SERVER_REFUSED(R"({"type":"teleport"})", E::UnknownType, "type");
    EXPECT_SERVER_REFUSED(R"({"type":"set_camera","seq":1,"eye":[0,0,1]})", E::UnknownType, "type");
}

TEST(ServerMessageDecoder, RejectsMalformedAndOverflowingJson) {
    EXPECT_SERVER_REFUSED("{]", E::MalformedJson, "");
    EXPECT_SERVER_REFUSED(R"({"type":"stats","seq":1,"fps":1e999})", E::OutOfRange, "fps");
}

}  // namespace
}  // namespace obscura::protocol
