// Every refusal the client-message decoder documents (PROTOCOL.md "Client
// messages", "Errors"), plus defaults and unknown-field handling.
#include <string>

#include <gtest/gtest.h>

#include "DecoderTestSupport.h"

namespace obscura::protocol {
namespace {

using test::clientError;
using test::clientOk;
using E = ErrorCode;

std::string camera(const std::string& fields) {
    return R"({"type":"set_camera","seq":1,)" + fields + "}";
}

// --- envelope: size, syntax, type, seq ---------------------------------------

TEST(ClientMessageDecoder, RejectsOversizedMessage) {
    Limits limits;
    limits.maxMessageBytes = 64;
    const std::string text = R"({"type":"bye","seq":1,"reason":")" + std::string(64, 'x') + "\"}";
    const auto e = clientError(text, limits);
    EXPECT_EQ(e.code, E::TooLarge);
    EXPECT_TRUE(decodeClientMessage(R"({"type":"bye","seq":1})", limits));
}

TEST(ClientMessageDecoder, RejectsDefaultOversizedMessage) {
    const std::string text =
        R"({"type":"bye","seq":1,"reason":")" + std::string(1u << 20, 'x') + "\"}";
    EXPECT_EQ(clientError(text).code, E::TooLarge);
}

TEST(ClientMessageDecoder, RejectsDeepNesting) {
    const std::string deep = std::string(100, '[') + std::string(100, ']');
    EXPECT_CLIENT_REFUSED(
        R"({"type":"set_method","seq":1,"name":"ea","parameters":{"a":)" + deep + "}}", E::TooLarge,
        "");
}

TEST(ClientMessageDecoder, BracketsInsideStringsDoNotCountAsNesting) {
    const std::string text = R"({"type":"bye","seq":1,"reason":")" + std::string(100, '[') + "\"}";
    EXPECT_TRUE(decodeClientMessage(text));
}

TEST(ClientMessageDecoder, RejectsMalformedJson) {
    for (const char* text : {"", "{", "not json", R"({"type":"bye","seq":1}x)", R"({"type":})",
                             R"({'type':'bye'})", R"({"type":"bye","seq":1,})"})
        EXPECT_CLIENT_REFUSED(text, E::MalformedJson, "");
}

TEST(ClientMessageDecoder, RejectsInvalidUtf8) {
    EXPECT_CLIENT_REFUSED("{\"type\":\"bye\",\"seq\":1,\"reason\":\"\xff\xfe\"}", E::MalformedJson,
                          "");
}

TEST(ClientMessageDecoder, RejectsNaNLiteral) {
    // JSON has no NaN; the literal is a syntax error, never a number.
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,NaN,3])"), E::MalformedJson, "");
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,0,3],"fov":nan)"), E::MalformedJson, "");
}

TEST(ClientMessageDecoder, RejectsInfinityLiteral) {
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,Infinity,3])"), E::MalformedJson, "");
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,-Infinity,3])"), E::MalformedJson, "");
}

TEST(ClientMessageDecoder, RejectsNaNCamera) {
    // 1e999 is valid JSON syntax but overflows a double: the way Inf (and,
    // via Inf-Inf, NaN) would reach the renderer.
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,1e999,3])"), E::OutOfRange, "eye");
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,-1e999,3])"), E::OutOfRange, "eye");
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,0,3],"fov":1e999)"), E::OutOfRange, "fov");
}

TEST(ClientMessageDecoder, RejectsNonObjectMessage) {
    for (const char* text : {"[]", "1", "\"hello\"", "null", "true"})
        EXPECT_CLIENT_REFUSED(text, E::BadValue, "");
}

TEST(ClientMessageDecoder, RejectsMissingType) {
    EXPECT_CLIENT_REFUSED(R"({"seq":1})", E::MissingField, "type");
}

TEST(ClientMessageDecoder, RejectsNonStringType) {
    EXPECT_CLIENT_REFUSED(R"({"type":5,"seq":1})", E::BadValue, "type");
}

TEST(ClientMessageDecoder, RejectsUnknownType) {
    const auto e = clientError(R"({"type":"set_colour","seq":17})");
    EXPECT_EQ(e.code, E::UnknownType);
    EXPECT_EQ(e.field, "type");
    EXPECT_EQ(e.seq, 17u);  // so the error reply can name the input
}

TEST(ClientMessageDecoder, RejectsServerMessageType) {
    EXPECT_CLIENT_REFUSED(R"({"type":"welcome","seq":1})", E::UnknownType, "type");
}

TEST(ClientMessageDecoder, RejectsMissingSeq) {
    const auto e = clientError(R"({"type":"get_stats"})");
    EXPECT_EQ(e.code, E::MissingField);
    EXPECT_EQ(e.field, "seq");
    EXPECT_FALSE(e.seq.has_value());
}

TEST(ClientMessageDecoder, RejectsBadSeq) {
    EXPECT_CLIENT_REFUSED(R"({"type":"get_stats","seq":-1})", E::OutOfRange, "seq");
    EXPECT_CLIENT_REFUSED(R"({"type":"get_stats","seq":4294967296})", E::OutOfRange, "seq");
    EXPECT_CLIENT_REFUSED(R"({"type":"get_stats","seq":1.5})", E::BadValue, "seq");
    EXPECT_CLIENT_REFUSED(R"({"type":"get_stats","seq":"1"})", E::BadValue, "seq");
    EXPECT_CLIENT_REFUSED(R"({"type":"get_stats","seq":[1]})", E::BadValue, "seq");
    EXPECT_CLIENT_REFUSED(R"({"type":"get_stats","seq":1e30})", E::OutOfRange, "seq");
}

TEST(ClientMessageDecoder, AcceptsIntegralFloatSeq) {
    EXPECT_EQ(seqOf(clientOk(R"({"type":"get_stats","seq":7.0})")), 7u);
}

TEST(ClientMessageDecoder, ReportsSeqOfMessageWithBadBody) {
    const auto e = clientError(camera(R"("eye":[0,0,"3"])"));
    EXPECT_EQ(e.seq, 1u);
    EXPECT_EQ(e.field, "eye[2]");
}

TEST(ClientMessageDecoder, ErrorsConvertToErrorReplies) {
    const auto e = clientError(camera(R"("eye":[0,0,3],"fov":500)"));
    const ErrorMessage reply = toErrorMessage(e);
    EXPECT_EQ(reply.code, E::OutOfRange);
    EXPECT_EQ(reply.field, "fov");
    EXPECT_EQ(reply.seq, 1u);
    EXPECT_FALSE(reply.message.empty());
}

// --- unknown fields ------------------------------------------------------------

TEST(ClientMessageDecoder, ListsUnknownFieldsWithoutRefusing) {
    auto decoded = decodeClientMessage(
        R"({"type":"set_camera","seq":1,"orbit":{"azimuth":1,"elevation":2,"distance":3,"roll":4},"colour":"red","fov":40})");
    ASSERT_TRUE(decoded);
    EXPECT_EQ(decoded->unknownFields, (std::vector<std::string>{"orbit.roll", "colour"}));
    EXPECT_EQ(std::get<SetCamera>(decoded->message).fov, 40.0);
}

TEST(ClientMessageDecoder, ListsUnknownFieldsOfArrayElements) {
    auto decoded = decodeClientMessage(
        R"({"type":"set_tf","seq":1,"points":[{"value":0,"rgba":[0,0,0,0],"note":"x"},{"value":1,"rgba":[1,1,1,1]}]})");
    ASSERT_TRUE(decoded);
    EXPECT_EQ(decoded->unknownFields, (std::vector<std::string>{"points[0].note"}));
}

TEST(ClientMessageDecoder, FieldsOfTheOtherLightKindAreUnknown) {
    auto decoded = decodeClientMessage(
        R"({"type":"set_light","seq":1,"kind":"point","position":[1,2,3],"direction":[0,0,1]})");
    ASSERT_TRUE(decoded);
    EXPECT_EQ(decoded->unknownFields, (std::vector<std::string>{"direction"}));
}

TEST(ClientMessageDecoder, NullCountsAsAbsent) {
    const auto m = std::get<SetCamera>(clientOk(camera(R"("eye":[0,0,3],"fov":null,"up":null)")));
    EXPECT_EQ(m.fov, 45.0);
    EXPECT_EQ(std::get<LookAt>(m.pose).up, (Vec3{0, 1, 0}));
    EXPECT_CLIENT_REFUSED(R"({"type":"get_stats","seq":null})", E::MissingField, "seq");
}

TEST(ClientMessageDecoder, DuplicateKeysLastWins) {
    EXPECT_EQ(seqOf(clientOk(R"({"type":"get_stats","seq":1,"seq":2})")), 2u);
}

// --- hello / auth / datasets ---------------------------------------------------

TEST(ClientMessageDecoder, HelloDefaultsMinVersionToVersion) {
    const auto m = std::get<Hello>(clientOk(R"({"type":"hello","seq":0,"protocol_version":3})"));
    EXPECT_EQ(m.protocolVersion, 3u);
    EXPECT_EQ(m.minProtocolVersion, 3u);
    EXPECT_EQ(m.client, "");
}

TEST(ClientMessageDecoder, RejectsBadHello) {
    EXPECT_CLIENT_REFUSED(R"({"type":"hello","seq":0})", E::MissingField, "protocol_version");
    EXPECT_CLIENT_REFUSED(R"({"type":"hello","seq":0,"protocol_version":0})", E::OutOfRange,
                          "protocol_version");
    EXPECT_CLIENT_REFUSED(R"({"type":"hello","seq":0,"protocol_version":"1"})", E::BadValue,
                          "protocol_version");
    EXPECT_CLIENT_REFUSED(
        R"({"type":"hello","seq":0,"protocol_version":1,"min_protocol_version":2})", E::BadValue,
        "min_protocol_version");
    EXPECT_CLIENT_REFUSED(R"({"type":"hello","seq":0,"protocol_version":1,"client":7})",
                          E::BadValue, "client");
}

TEST(ClientMessageDecoder, RejectsEmptyToken) {
    EXPECT_CLIENT_REFUSED(R"({"type":"auth","seq":1,"token":""})", E::BadValue, "token");
    EXPECT_CLIENT_REFUSED(R"({"type":"auth","seq":1})", E::MissingField, "token");
}

TEST(ClientMessageDecoder, RejectsOverlongString) {
    const std::string token(Limits{}.maxStringBytes + 1, 't');
    EXPECT_CLIENT_REFUSED(R"({"type":"auth","seq":1,"token":")" + token + "\"}", E::TooLarge,
                          "token");
}

TEST(ClientMessageDecoder, RejectsBadOpenDataset) {
    EXPECT_CLIENT_REFUSED(R"({"type":"open_dataset","seq":1})", E::MissingField, "dataset_id");
    EXPECT_CLIENT_REFUSED(R"({"type":"open_dataset","seq":1,"dataset_id":3})", E::BadValue,
                          "dataset_id");
    EXPECT_CLIENT_REFUSED(R"({"type":"open_dataset","seq":1,"dataset_id":"a","labels":7})",
                          E::BadValue, "labels");
}

TEST(ClientMessageDecoder, OpenDatasetLabelsAreOptional) {
    const auto plain = std::get<OpenDataset>(
        clientOk(R"({"type":"open_dataset","seq":1,"dataset_id":"demo:phantom:64"})"));
    EXPECT_EQ(plain.labels, "");
    const auto labelled = std::get<OpenDataset>(
        clientOk(R"({"type":"open_dataset","seq":2,"dataset_id":"demo:phantom:64",)"
                 R"("labels":"demo:phantom-labels:64"})"));
    EXPECT_EQ(labelled.datasetId, "demo:phantom:64");
    EXPECT_EQ(labelled.labels, "demo:phantom-labels:64");
}

// --- uploads ---------------------------------------------------------------------

std::string uploadBegin(const std::string& size, const std::string& sha) {
    return R"({"type":"upload_begin","seq":1,"name":"n","file_name":"a.nrrd","total_size":)" +
           size + R"(,"sha256":")" + sha + "\"}";
}

TEST(ClientMessageDecoder, RejectsUploadAboveLimit) {
    const std::string sha(64, '0');
    EXPECT_TRUE(decodeClientMessage(uploadBegin(std::to_string(Limits{}.maxUploadBytes), sha)));
    EXPECT_CLIENT_REFUSED(uploadBegin(std::to_string(Limits{}.maxUploadBytes + 1), sha),
                          E::TooLarge, "total_size");
    EXPECT_CLIENT_REFUSED(uploadBegin("0", sha), E::OutOfRange, "total_size");
    EXPECT_CLIENT_REFUSED(uploadBegin("-5", sha), E::OutOfRange, "total_size");
}

TEST(ClientMessageDecoder, RejectsBadSha256) {
    EXPECT_CLIENT_REFUSED(uploadBegin("10", std::string(63, 'a')), E::BadValue, "sha256");
    EXPECT_CLIENT_REFUSED(uploadBegin("10", std::string(64, 'A')), E::BadValue, "sha256");
    EXPECT_CLIENT_REFUSED(uploadBegin("10", std::string(64, 'g')), E::BadValue, "sha256");
}

std::string uploadChunk(const std::string& offset, const std::string& data) {
    return R"({"type":"upload_chunk","seq":1,"upload_id":1,"offset":)" + offset + R"(,"data":)" +
           data + "}";
}

TEST(ClientMessageDecoder, DecodesBase64Chunk) {
    const auto m = std::get<UploadChunk>(clientOk(uploadChunk("0", R"("AAEC/w==")")));
    EXPECT_EQ(m.data, (std::vector<std::uint8_t>{0, 1, 2, 255}));
}

TEST(ClientMessageDecoder, RejectsBadBase64Chunk) {
    EXPECT_CLIENT_REFUSED(uploadChunk("0", R"("AAEC/w=")"), E::BadValue, "data");
    EXPECT_CLIENT_REFUSED(uploadChunk("0", R"("AA EC/w==")"), E::BadValue, "data");
    EXPECT_CLIENT_REFUSED(uploadChunk("0", R"("AAE*")"), E::BadValue, "data");
    EXPECT_CLIENT_REFUSED(uploadChunk("0", R"("")"), E::BadValue, "data");
    EXPECT_CLIENT_REFUSED(uploadChunk("0", "[1,2]"), E::BadValue, "data");
}

TEST(ClientMessageDecoder, RejectsOversizedChunk) {
    Limits limits;
    limits.maxUploadChunkBytes = 3;
    EXPECT_TRUE(decodeClientMessage(uploadChunk("0", R"("AAEC")"), limits));
    EXPECT_EQ(clientError(uploadChunk("0", R"("AAECAw==")"), limits).code, E::TooLarge);
    EXPECT_EQ(clientError(uploadChunk("0", "\"" + std::string(4000, 'A') + "\""), limits).field,
              "data");
}

TEST(ClientMessageDecoder, RejectsChunkBeyondUploadLimit) {
    const std::string limit = std::to_string(Limits{}.maxUploadBytes);
    EXPECT_CLIENT_REFUSED(uploadChunk(limit, R"("AAEC")"), E::TooLarge, "offset");
    EXPECT_CLIENT_REFUSED(uploadChunk(limit + "1", R"("AAEC")"), E::OutOfRange, "offset");
}

TEST(ClientMessageDecoder, RejectsUploadEndWithoutId) {
    EXPECT_CLIENT_REFUSED(R"({"type":"upload_end","seq":1})", E::MissingField, "upload_id");
}

// --- camera ------------------------------------------------------------------------

TEST(ClientMessageDecoder, CameraDefaults) {
    const auto m = std::get<SetCamera>(clientOk(camera(R"("eye":[1,2,3])")));
    const auto& look = std::get<LookAt>(m.pose);
    EXPECT_EQ(look.eye, (Vec3{1, 2, 3}));
    EXPECT_EQ(look.target, (Vec3{0, 0, 0}));
    EXPECT_EQ(look.up, (Vec3{0, 1, 0}));
    EXPECT_EQ(m.projection, Projection::Perspective);
    EXPECT_EQ(m.fov, 45.0);
}

TEST(ClientMessageDecoder, DecodesOrbitCamera) {
    const auto m = std::get<SetCamera>(clientOk(camera(
        R"("orbit":{"azimuth":-30,"elevation":90,"distance":2,"target":[1,1,1]},"projection":"orthographic")")));
    const auto& orbit = std::get<Orbit>(m.pose);
    EXPECT_EQ(orbit.azimuth, -30.0);
    EXPECT_EQ(orbit.elevation, 90.0);
    EXPECT_EQ(orbit.target, (Vec3{1, 1, 1}));
    EXPECT_EQ(m.projection, Projection::Orthographic);
}

TEST(ClientMessageDecoder, RejectsWrongTypesInCamera) {
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,0])"), E::BadValue, "eye");
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,0,3,4])"), E::BadValue, "eye");
    EXPECT_CLIENT_REFUSED(camera(R"("eye":"0,0,3")"), E::BadValue, "eye");
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,"1",3])"), E::BadValue, "eye[1]");
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,true,3])"), E::BadValue, "eye[1]");
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,null,3])"), E::BadValue, "eye[1]");
    EXPECT_CLIENT_REFUSED(camera(R"("eye":{"x":0})"), E::BadValue, "eye");
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,0,3],"fov":"wide")"), E::BadValue, "fov");
    EXPECT_CLIENT_REFUSED(camera(R"("orbit":[1,2,3])"), E::BadValue, "orbit");
}

TEST(ClientMessageDecoder, RejectsOutOfRangeCamera) {
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,0,1e7])"), E::OutOfRange, "eye[2]");
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,0,3],"target":[-1e300,0,0])"), E::OutOfRange,
                          "target[0]");
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,0,3],"fov":0)"), E::OutOfRange, "fov");
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,0,3],"fov":180)"), E::OutOfRange, "fov");
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,0,3],"fov":-5)"), E::OutOfRange, "fov");
}

TEST(ClientMessageDecoder, RejectsDegenerateLookAt) {
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[1,1,1],"target":[1,1,1])"), E::BadValue, "target");
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,0,3],"up":[0,0,0])"), E::BadValue, "up");
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,0,3],"up":[0,0,-2])"), E::BadValue, "up");
}

TEST(ClientMessageDecoder, RejectsBadOrbit) {
    EXPECT_CLIENT_REFUSED(camera(R"("orbit":{"azimuth":0,"elevation":0,"distance":0})"),
                          E::OutOfRange, "orbit.distance");
    EXPECT_CLIENT_REFUSED(camera(R"("orbit":{"azimuth":0,"elevation":91,"distance":1})"),
                          E::OutOfRange, "orbit.elevation");
    EXPECT_CLIENT_REFUSED(camera(R"("orbit":{"azimuth":400,"elevation":0,"distance":1})"),
                          E::OutOfRange, "orbit.azimuth");
    EXPECT_CLIENT_REFUSED(camera(R"("orbit":{"azimuth":0,"elevation":0})"), E::MissingField,
                          "orbit.distance");
    EXPECT_CLIENT_REFUSED(
        camera(R"("orbit":{"azimuth":0,"elevation":0,"distance":1,"target":[0,0]})"), E::BadValue,
        "orbit.target");
}

TEST(ClientMessageDecoder, RejectsAmbiguousOrMissingPose) {
    EXPECT_CLIENT_REFUSED(
        camera(R"("eye":[0,0,3],"orbit":{"azimuth":0,"elevation":0,"distance":1})"), E::BadValue,
        "orbit");
    EXPECT_CLIENT_REFUSED(camera(R"("fov":30)"), E::MissingField, "eye");
}

TEST(ClientMessageDecoder, RejectsUnknownProjection) {
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,0,3],"projection":"fisheye")"), E::BadValue,
                          "projection");
    EXPECT_CLIENT_REFUSED(camera(R"("eye":[0,0,3],"projection":1)"), E::BadValue, "projection");
}

// --- light ---------------------------------------------------------------------------

std::string light(const std::string& fields) {
    return R"({"type":"set_light","seq":1)" + (fields.empty() ? "" : "," + fields) + "}";
}

TEST(ClientMessageDecoder, LightDefaults) {
    const auto m = std::get<SetLight>(clientOk(light("")));
    EXPECT_EQ(m.kind, LightKind::Directional);
    EXPECT_EQ(m.space, LightSpace::Camera);
    EXPECT_EQ(m.color, (Vec3{1, 1, 1}));
    EXPECT_EQ(m.intensity, 1.0);
}

TEST(ClientMessageDecoder, RejectsBadLight) {
    EXPECT_CLIENT_REFUSED(light(R"("kind":"spot")"), E::BadValue, "kind");
    EXPECT_CLIENT_REFUSED(light(R"("space":"screen")"), E::BadValue, "space");
    EXPECT_CLIENT_REFUSED(light(R"("direction":[0,0,0])"), E::BadValue, "direction");
    EXPECT_CLIENT_REFUSED(light(R"("color":[1.5,0,0])"), E::OutOfRange, "color[0]");
    EXPECT_CLIENT_REFUSED(light(R"("color":[1,0,-0.1])"), E::OutOfRange, "color[2]");
    EXPECT_CLIENT_REFUSED(light(R"("intensity":-1)"), E::OutOfRange, "intensity");
    EXPECT_CLIENT_REFUSED(light(R"("intensity":1e999)"), E::OutOfRange, "intensity");
    EXPECT_CLIENT_REFUSED(light(R"("kind":"point","position":[0,0])"), E::BadValue, "position");
}

// --- transfer function -----------------------------------------------------------------

std::string tf(const std::string& points, const std::string& domain = "") {
    return R"({"type":"set_tf","seq":1,)" +
           (domain.empty() ? "" : R"("domain":")" + domain + "\",") + R"("points":)" + points + "}";
}

TEST(ClientMessageDecoder, DecodesTransferFunction) {
    const auto m = std::get<SetTransferFunction>(
        clientOk(tf(R"([{"value":0,"rgba":[0,0,0,0]},{"value":0.5,"rgba":[1,0.5,0.25,0.125]}])")));
    EXPECT_EQ(m.domain, TfDomain::Normalized);
    ASSERT_EQ(m.points.size(), 2u);
    EXPECT_EQ(m.points[1].rgba, (Rgba{1, 0.5, 0.25, 0.125}));
}

TEST(ClientMessageDecoder, RejectsDecreasingTfValues) {
    EXPECT_CLIENT_REFUSED(tf(R"([{"value":0.5,"rgba":[0,0,0,0]},{"value":0.4,"rgba":[0,0,0,0]}])"),
                          E::BadValue, "points[1].value");
}

TEST(ClientMessageDecoder, RejectsBadTfPoints) {
    EXPECT_CLIENT_REFUSED(tf("[]"), E::BadValue, "points");
    EXPECT_CLIENT_REFUSED(tf("{}"), E::BadValue, "points");
    EXPECT_CLIENT_REFUSED(R"({"type":"set_tf","seq":1})", E::MissingField, "points");
    EXPECT_CLIENT_REFUSED(tf("[5]"), E::BadValue, "points[0]");
    EXPECT_CLIENT_REFUSED(tf(R"([{"rgba":[0,0,0,0]}])"), E::MissingField, "points[0].value");
    EXPECT_CLIENT_REFUSED(tf(R"([{"value":0,"rgba":[0,0,0]}])"), E::BadValue, "points[0].rgba");
    EXPECT_CLIENT_REFUSED(tf(R"([{"value":0,"rgba":[0,0,0,2]}])"), E::OutOfRange,
                          "points[0].rgba[3]");
    EXPECT_CLIENT_REFUSED(tf(R"([{"value":1.5,"rgba":[0,0,0,0]}])"), E::OutOfRange,
                          "points[0].value");
    EXPECT_CLIENT_REFUSED(tf(R"([{"value":0,"rgba":[0,0,0,0]}])", "log"), E::BadValue, "domain");
}

TEST(ClientMessageDecoder, DataDomainAllowsAnyFiniteValue) {
    const auto m = std::get<SetTransferFunction>(clientOk(
        tf(R"([{"value":-1024,"rgba":[0,0,0,0]},{"value":3071,"rgba":[1,1,1,1]}])", "data")));
    EXPECT_EQ(m.domain, TfDomain::Data);
    EXPECT_EQ(m.points[0].value, -1024.0);
}

TEST(ClientMessageDecoder, RejectsTooManyTfPoints) {
    std::string points = "[";
    for (std::uint32_t i = 0; i <= Limits{}.maxTfPoints; ++i)
        points += std::string(i ? "," : "") + R"({"value":0,"rgba":[0,0,0,0]})";
    points += "]";
    EXPECT_CLIENT_REFUSED(tf(points), E::TooLarge, "points");
}

// --- method, viewport, quality ------------------------------------------------------------

TEST(ClientMessageDecoder, MethodParametersDefaultToEmptyObject) {
    const auto m = std::get<SetMethod>(clientOk(R"({"type":"set_method","seq":1,"name":"ea"})"));
    EXPECT_EQ(m.parameters, nlohmann::json::object());
}

TEST(ClientMessageDecoder, MethodParametersAreOpaqueToUnknownFields) {
    auto decoded = decodeClientMessage(
        R"({"type":"set_method","seq":1,"name":"phong","parameters":{"anything":[1,{"x":2}]}})");
    ASSERT_TRUE(decoded);
    EXPECT_TRUE(decoded->unknownFields.empty());
}

TEST(ClientMessageDecoder, RejectsBadSetMethod) {
    EXPECT_CLIENT_REFUSED(R"({"type":"set_method","seq":1})", E::MissingField, "name");
    EXPECT_CLIENT_REFUSED(R"({"type":"set_method","seq":1,"name":""})", E::BadValue, "name");
    EXPECT_CLIENT_REFUSED(R"({"type":"set_method","seq":1,"name":"ea","parameters":[1]})",
                          E::BadValue, "parameters");
}

std::string viewport(const std::string& w, const std::string& h) {
    return R"({"type":"set_viewport","seq":1,"width":)" + w + R"(,"height":)" + h + "}";
}

TEST(ClientMessageDecoder, RejectsZeroViewport) {
    EXPECT_CLIENT_REFUSED(viewport("0", "100"), E::OutOfRange, "width");
    EXPECT_CLIENT_REFUSED(viewport("100", "0"), E::OutOfRange, "height");
}

TEST(ClientMessageDecoder, RejectsNegativeViewport) {
    EXPECT_CLIENT_REFUSED(viewport("-640", "480"), E::OutOfRange, "width");
    EXPECT_CLIENT_REFUSED(viewport("640", "-1"), E::OutOfRange, "height");
}

TEST(ClientMessageDecoder, RejectsHugeViewport) {
    EXPECT_TRUE(decodeClientMessage(viewport("8192", "8192")));
    EXPECT_CLIENT_REFUSED(viewport("8193", "1"), E::OutOfRange, "width");
    EXPECT_CLIENT_REFUSED(viewport("1", "100000000000"), E::OutOfRange, "height");
    Limits limits;
    limits.maxPixels = 1920 * 1080;
    EXPECT_TRUE(decodeClientMessage(viewport("1920", "1080"), limits));
    const auto e = clientError(viewport("1920", "1081"), limits);
    EXPECT_EQ(e.code, E::TooLarge);
    EXPECT_EQ(e.field, "width");
}

TEST(ClientMessageDecoder, RejectsFractionalViewport) {
    EXPECT_CLIENT_REFUSED(viewport("640.5", "480"), E::BadValue, "width");
    EXPECT_CLIENT_REFUSED(viewport("\"640\"", "480"), E::BadValue, "width");
    EXPECT_EQ(std::get<SetViewport>(clientOk(viewport("640.0", "480"))).width, 640u);
}

TEST(ClientMessageDecoder, RejectsMissingViewportField) {
    EXPECT_CLIENT_REFUSED(R"({"type":"set_viewport","seq":1,"width":5})", E::MissingField,
                          "height");
}

std::string quality(const std::string& fields) {
    return R"({"type":"set_quality","seq":1,)" + fields + "}";
}

TEST(ClientMessageDecoder, RejectsBadQuality) {
    EXPECT_CLIENT_REFUSED(quality(R"("jpeg_quality":0)"), E::OutOfRange, "jpeg_quality");
    EXPECT_CLIENT_REFUSED(quality(R"("jpeg_quality":101)"), E::OutOfRange, "jpeg_quality");
    EXPECT_CLIENT_REFUSED(quality(R"("encoding":"webp")"), E::BadValue, "encoding");
    EXPECT_CLIENT_REFUSED(quality(R"("interactive_scale":0)"), E::OutOfRange, "interactive_scale");
    EXPECT_CLIENT_REFUSED(quality(R"("interactive_scale":1.5)"), E::OutOfRange,
                          "interactive_scale");
    EXPECT_CLIENT_REFUSED(quality(R"("still_quality":100)"), E::OutOfRange, "still_quality");
}

TEST(ClientMessageDecoder, QualityDefaults) {
    const auto m = std::get<SetQuality>(clientOk(quality(R"("encoding":"raw")")));
    EXPECT_EQ(m.encoding, Encoding::Raw);
    EXPECT_EQ(m.jpegQuality, 85u);
    EXPECT_EQ(m.interactiveScale, 0.5);
    EXPECT_EQ(m.stillQuality, 1.0);
}

// --- pick, ack, sessions, tasks, bye -------------------------------------------------------

TEST(ClientMessageDecoder, RejectsBadPick) {
    EXPECT_CLIENT_REFUSED(R"({"type":"pick","seq":1,"x":-1,"y":0})", E::OutOfRange, "x");
    EXPECT_CLIENT_REFUSED(R"({"type":"pick","seq":1,"x":0,"y":8192})", E::OutOfRange, "y");
    EXPECT_CLIENT_REFUSED(R"({"type":"pick","seq":1,"x":0})", E::MissingField, "y");
    EXPECT_CLIENT_REFUSED(R"({"type":"pick","seq":1,"x":0.5,"y":0})", E::BadValue, "x");
}

TEST(ClientMessageDecoder, RejectsBadFrameAck) {
    EXPECT_CLIENT_REFUSED(R"({"type":"frame_ack","seq":1})", E::MissingField, "frame_id");
    EXPECT_CLIENT_REFUSED(R"({"type":"frame_ack","seq":1,"frame_id":-3})", E::OutOfRange,
                          "frame_id");
    EXPECT_CLIENT_REFUSED(R"({"type":"frame_ack","seq":1,"frame_id":3,"held_ms":-1})",
                          E::OutOfRange, "held_ms");
    EXPECT_CLIENT_REFUSED(R"({"type":"frame_ack","seq":1,"frame_id":3,"held_ms":60001})",
                          E::OutOfRange, "held_ms");
    EXPECT_CLIENT_REFUSED(R"({"type":"frame_ack","seq":1,"frame_id":3,"held_ms":"5"})", E::BadValue,
                          "held_ms");
}

TEST(ClientMessageDecoder, RejectsBadJoinSession) {
    EXPECT_CLIENT_REFUSED(R"({"type":"join_session","seq":1})", E::MissingField, "share_token");
    EXPECT_CLIENT_REFUSED(R"({"type":"join_session","seq":1,"share_token":"s","role":"owner"})",
                          E::BadValue, "role");
    EXPECT_EQ(
        std::get<JoinSession>(clientOk(R"({"type":"join_session","seq":1,"share_token":"s"})"))
            .role,
        SessionRole::Viewer);
}

TEST(ClientMessageDecoder, RejectsBadRevokeShare) {
    EXPECT_CLIENT_REFUSED(R"({"type":"revoke_share","seq":1})", E::MissingField, "share_token");
    EXPECT_CLIENT_REFUSED(R"({"type":"revoke_share","seq":1,"share_token":""})", E::BadValue,
                          "share_token");
}

// Error replies never echo a large part of the input back (issue: errors
// were free to send and echoed up to 1 MiB of `type`).
TEST(ClientMessageDecoder, ErrorsEchoAtMostAFewHundredBytes) {
    const std::string longType(200000, 'x');
    auto decoded = decodeClientMessage(R"({"type":")" + longType + R"(","seq":1})", Limits{});
    ASSERT_FALSE(decoded);
    EXPECT_EQ(decoded.error().code, E::UnknownType);
    EXPECT_LE(decoded.error().message.size(), MAX_ECHO_MESSAGE_BYTES + 3);
    const std::string longKey(3000, 'k');
    auto nested = decodeClientMessage(
        R"({"type":"set_light","seq":1,"kind":"directional","direction":{")" + longKey + R"(":1}})",
        Limits{});
    ASSERT_FALSE(nested);
    EXPECT_LE(nested.error().field.size(), MAX_ECHO_FIELD_BYTES + 3);
    EXPECT_LE(nested.error().message.size(), MAX_ECHO_MESSAGE_BYTES + 3);
    EXPECT_EQ(clipForEcho("\xc3\xa9\xc3\xa9", 3), "\xc3\xa9...");
}

TEST(ClientMessageDecoder, RejectsBadCancelTask) {
    EXPECT_CLIENT_REFUSED(R"({"type":"cancel_task","seq":1,"task_id":"x"})", E::BadValue,
                          "task_id");
}

TEST(ClientMessageDecoder, ByeReasonIsOptional) {
    EXPECT_EQ(std::get<ClientBye>(clientOk(R"({"type":"bye","seq":9})")).reason, "");
    EXPECT_CLIENT_REFUSED(R"({"type":"bye","seq":9,"reason":false})", E::BadValue, "reason");
}

TEST(ClientMessageDecoder, BodylessMessagesDecode) {
    EXPECT_TRUE(
        std::holds_alternative<ListDatasets>(clientOk(R"({"type":"list_datasets","seq":1})")));
    EXPECT_TRUE(
        std::holds_alternative<RequestStill>(clientOk(R"({"type":"request_still","seq":1})")));
    EXPECT_TRUE(std::holds_alternative<Screenshot>(clientOk(R"({"type":"screenshot","seq":1})")));
    EXPECT_TRUE(std::holds_alternative<GetStats>(clientOk(R"({"type":"get_stats","seq":1})")));
}

TEST(ClientMessageDecoder, ScreenshotAnnotateIsAnOptionalBool) {
    EXPECT_FALSE(std::get<Screenshot>(clientOk(R"({"type":"screenshot","seq":1})")).annotate);
    EXPECT_TRUE(std::get<Screenshot>(clientOk(R"({"type":"screenshot","seq":1,"annotate":true})"))
                    .annotate);
    EXPECT_CLIENT_REFUSED(R"({"type":"screenshot","seq":1,"annotate":1})", E::BadValue, "annotate");
    EXPECT_CLIENT_REFUSED(R"({"type":"screenshot","seq":1,"annotate":"yes"})", E::BadValue,
                          "annotate");
}

TEST(ClientMessageDecoder, SetOverlaysSlicePlanesIsAnOptionalBoolOffByDefault) {
    EXPECT_FALSE(std::get<SetOverlays>(clientOk(R"({"type":"set_overlays","seq":1})")).slicePlanes);
    EXPECT_TRUE(
        std::get<SetOverlays>(clientOk(R"({"type":"set_overlays","seq":1,"slice_planes":true})"))
            .slicePlanes);
    EXPECT_CLIENT_REFUSED(R"({"type":"set_overlays","seq":1,"slice_planes":"on"})", E::BadValue,
                          "slice_planes");
    EXPECT_CLIENT_REFUSED(R"({"type":"set_overlays","seq":1,"slice_planes":[true]})", E::BadValue,
                          "slice_planes");
    EXPECT_CLIENT_REFUSED(R"({"type":"set_overlays","slice_planes":true})", E::MissingField, "seq");
}

TEST(ClientMessageDecoder, AddMeshDefaultsAndReadsItsTransform) {
    const auto plain = std::get<AddMesh>(
        clientOk(R"({"type":"add_mesh","seq":1,"name":"a","source":"demo:plate"})"));
    EXPECT_EQ(plain.transform, AddMesh{}.transform);
    EXPECT_EQ(plain.opacity, 1.0);
    const auto moved = std::get<AddMesh>(
        clientOk(R"({"type":"add_mesh","seq":2,"name":"a","source":"m/x.stl","opacity":0.5,)"
                 R"("color":[1,0,0],"transform":[2,0,0,5, 0,2,0,6, 0,0,2,7, 0,0,0,1]})"));
    EXPECT_EQ(moved.transform[3], 5.0);
    EXPECT_EQ(moved.transform[10], 2.0);
    EXPECT_EQ(moved.color, (Vec3{1, 0, 0}));
    EXPECT_EQ(std::get<RemoveMesh>(clientOk(R"({"type":"remove_mesh","seq":3,"name":"a"})")).name,
              "a");
}

TEST(ClientMessageDecoder, RejectsBadAddMesh) {
    const std::string head = R"({"type":"add_mesh","seq":1,"name":"a","source":"demo:plate",)";
    EXPECT_CLIENT_REFUSED(R"({"type":"add_mesh","seq":1,"name":"a"})", E::MissingField, "source");
    EXPECT_CLIENT_REFUSED(R"({"type":"add_mesh","seq":1,"source":"demo:plate"})", E::MissingField,
                          "name");
    EXPECT_CLIENT_REFUSED(head + R"("transform":[1,0,0,0, 0,1,0,0, 0,0,1,0]})", E::BadValue,
                          "transform");
    EXPECT_CLIENT_REFUSED(head + R"("transform":[1,0,0,0, 0,1,0,0, 0,0,0,0, 0,0,0,1]})",
                          E::BadValue, "transform");  // singular
    EXPECT_CLIENT_REFUSED(head + R"("transform":[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0.5,0,1]})",
                          E::BadValue, "transform");  // projective
    EXPECT_CLIENT_REFUSED(head + R"("transform":[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,"x"]})",
                          E::BadValue, "transform[15]");
    EXPECT_CLIENT_REFUSED(head + R"("opacity":1.5})", E::OutOfRange, "opacity");
    EXPECT_CLIENT_REFUSED(head + R"("color":[2,0,0]})", E::OutOfRange, "color[0]");
    EXPECT_CLIENT_REFUSED(R"({"type":"remove_mesh","seq":1})", E::MissingField, "name");
}

}  // namespace
}  // namespace obscura::protocol
