// protocol/schema/obscura-protocol.schema.json is the normative machine-
// readable spec. These tests hold the code to it: the same message types,
// enums, error codes, required fields, defaults, ranges and binary layouts,
// and every encoded message valid against it.
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "ProtocolSamples.h"
#include "SchemaSubsetValidator.h"
#include "obscura/protocol/ClientCodec.h"
#include "obscura/protocol/FrameHeader.h"
#include "obscura/protocol/ServerCodec.h"
#include "obscura/protocol/UploadChunkFrame.h"

namespace obscura::protocol {
namespace {

using nlohmann::json;

std::string readFile(const char* path) {
    std::ifstream in(path);
    EXPECT_TRUE(in) << path;
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

const json& schema() {
    static const json root = json::parse(readFile(OBSCURA_PROTOCOL_SCHEMA));
    return root;
}

const test::SchemaSubsetValidator& validator() {
    static const test::SchemaSubsetValidator v(schema());
    return v;
}

// The message names the schema defines under $defs/<prefix><type>.
std::set<std::string> schemaTypes(const std::string& prefix) {
    std::set<std::string> names;
    for (auto it = schema()["$defs"].begin(); it != schema()["$defs"].end(); ++it)
        if (it.key().rfind(prefix, 0) == 0) names.insert(it.key().substr(prefix.size()));
    return names;
}

template <typename Types>
std::set<std::string> codeTypes(const Types& types) {
    std::set<std::string> names;
    for (std::string_view t : types) names.insert(std::string(t));
    return names;
}

void expectUnionLists(const std::string& unionName, const std::string& prefix) {
    std::set<std::string> refs;
    for (const json& option : schema()["$defs"][unionName]["oneOf"])
        refs.insert(option["$ref"].get<std::string>());
    for (const std::string& type : schemaTypes(prefix)) {
        EXPECT_TRUE(refs.count("#/$defs/" + prefix + type)) << unionName << " lacks " << type;
        EXPECT_EQ(schema()["$defs"][prefix + type]["properties"]["type"]["const"], type);
    }
    EXPECT_EQ(refs.size(), schemaTypes(prefix).size());
}

TEST(ProtocolSchema, IsDraft202012WithTheProtocolVersion) {
    EXPECT_EQ(schema()["$schema"], "https://json-schema.org/draft/2020-12/schema");
    EXPECT_EQ(schema()["x-protocolVersion"], PROTOCOL_VERSION);
}

TEST(ProtocolSchema, DefinesEveryClientMessageAndNoOther) {
    EXPECT_EQ(schemaTypes("client_"), codeTypes(clientMessageTypes()));
    expectUnionLists("ClientMessage", "client_");
}

TEST(ProtocolSchema, DefinesEveryServerMessageAndNoOther) {
    EXPECT_EQ(schemaTypes("server_"), codeTypes(serverMessageTypes()));
    expectUnionLists("ServerMessage", "server_");
}

TEST(ProtocolSchema, ListsEveryErrorCode) {
    std::set<std::string> code;
    for (ErrorCode c : allErrorCodes()) code.insert(std::string(toString(c)));
    std::set<std::string> listed;
    for (const json& name : schema()["$defs"]["ErrorCode"]["enum"]) listed.insert(name);
    EXPECT_EQ(listed, code);
    for (ErrorCode c : allErrorCodes()) EXPECT_EQ(errorCodeFromString(toString(c)), c);
}

template <typename E>
void expectEnum(const char* name) {
    std::vector<std::string> code;
    for (const auto& [value, text] : EnumNames<E>::VALUES) code.emplace_back(text);
    std::vector<std::string> listed;
    for (const json& v : schema()["$defs"][name]["enum"]) listed.push_back(v);
    EXPECT_EQ(listed, code) << name;
}

TEST(ProtocolSchema, EnumsMatchTheCode) {
    expectEnum<Projection>("Projection");
    expectEnum<LightKind>("LightKind");
    expectEnum<LightSpace>("LightSpace");
    expectEnum<TfDomain>("TfDomain");
    expectEnum<Encoding>("Encoding");
    expectEnum<SessionRole>("SessionRole");
    expectEnum<ViewerChange>("ViewerChange");
}

TEST(ProtocolSchema, EveryEncodedMessageIsValid) {
    // Strict: a field the encoder writes but the schema does not document fails.
    for (const ClientMessage& m : test::clientSamples()) {
        const json doc = json::parse(encodeClientMessage(m));
        const auto& def = schema()["$defs"]["client_" + std::string(typeOf(m))];
        EXPECT_EQ(validator().validate(doc, def), std::vector<std::string>{}) << doc.dump();
        EXPECT_EQ(validator().validate(doc), std::vector<std::string>{}) << doc.dump();
    }
    for (const ServerMessage& m : test::serverSamples()) {
        const json doc = json::parse(encodeServerMessage(m));
        const auto& def = schema()["$defs"]["server_" + std::string(typeOf(m))];
        EXPECT_EQ(validator().validate(doc, def), std::vector<std::string>{}) << doc.dump();
        EXPECT_EQ(validator().validate(doc), std::vector<std::string>{}) << doc.dump();
    }
}

bool clientDecoderAccepts(const json& doc) {
    return decodeClientMessage(doc.dump()).ok();
}

template <typename Accepts>
void expectAgreement(const json& doc, const std::string& def, Accepts accepts,
                     const std::string& what) {
    const bool schemaOk = validator().validate(doc, schema()["$defs"][def]).empty();
    EXPECT_EQ(accepts(doc), schemaOk)
        << what << ": " << doc.dump() << "\nschema says " << (schemaOk ? "valid" : "invalid");
}

// Dropping a member: the decoder reports it missing exactly when the schema
// requires it. (Dropping can also change meaning, e.g. set_tf without
// "domain" is normalized and may then be out of range; that is not about
// required-ness.)
template <typename Decode>
void expectRequiredAgreement(const json& doc, const std::string& def, Decode decode,
                             const std::string& what) {
    const bool schemaOk = validator().validate(doc, schema()["$defs"][def]).empty();
    auto result = decode(doc.dump());
    const bool missing = !result && result.error().code == ErrorCode::MissingField;
    EXPECT_EQ(missing, !schemaOk) << what << ": " << doc.dump() << "\nschema says "
                                  << (schemaOk ? "valid" : "invalid");
}

Expected<Decoded<ClientMessage>> decodeClient(std::string_view text) {
    return decodeClientMessage(text);
}
Expected<Decoded<ServerMessage>> decodeServer(std::string_view text) {
    return decodeServerMessage(text);
}

TEST(ProtocolSchema, RequiredFieldsMatchTheDecoders) {
    for (const ClientMessage& m : test::clientSamples()) {
        const json doc = json::parse(encodeClientMessage(m));
        for (auto it = doc.begin(); it != doc.end(); ++it) {
            if (it.key() == "type") continue;
            json mutated = doc;
            mutated.erase(it.key());
            expectRequiredAgreement(mutated, "client_" + std::string(typeOf(m)), decodeClient,
                                    "without " + it.key());
        }
    }
    for (const ServerMessage& m : test::serverSamples()) {
        const json doc = json::parse(encodeServerMessage(m));
        for (auto it = doc.begin(); it != doc.end(); ++it) {
            if (it.key() == "type") continue;
            json mutated = doc;
            mutated.erase(it.key());
            expectRequiredAgreement(mutated, "server_" + std::string(typeOf(m)), decodeServer,
                                    "without " + it.key());
        }
    }
}

TEST(ProtocolSchema, TypesAndRangesMatchTheClientDecoder) {
    // Replacing a field by a value of another type or far out of range: the
    // decoder and the schema agree on every field of every client message.
    const json replacements[] = {"x", 10'000'000, -1, 0, json::array(), 0.5};
    for (const ClientMessage& m : test::clientSamples()) {
        const json doc = json::parse(encodeClientMessage(m));
        for (auto it = doc.begin(); it != doc.end(); ++it) {
            if (it.key() == "type") continue;
            for (const json& replacement : replacements) {
                json mutated = doc;
                mutated[it.key()] = replacement;
                expectAgreement(mutated, "client_" + std::string(typeOf(m)), clientDecoderAccepts,
                                it.key() + " = " + replacement.dump());
            }
        }
    }
}

// Keeps only what the schema requires, plus the members that select between
// alternatives (pose, light kind, TF domain, a pick hit, a measurement's
// points or region), so decoding fills in every default.
json minimal(const json& doc, const json& def) {
    json out = json::object();
    std::set<std::string> keep = {"type",     "eye",   "orbit", "kind",   "domain",
                                  "position", "voxel", "value", "points", "region"};
    for (const json& r : def.value("required", json::array())) keep.insert(r);
    for (auto it = doc.begin(); it != doc.end(); ++it)
        if (keep.count(it.key())) out[it.key()] = it.value();
    return out;
}

// Members the minimal message kept (selectors) are not defaults.
void expectDefaults(const json& encoded, const json& kept, const json& def,
                    const std::string& what) {
    for (auto it = def["properties"].begin(); it != def["properties"].end(); ++it) {
        if (!it->contains("default") || !encoded.contains(it.key()) || kept.contains(it.key()))
            continue;
        EXPECT_EQ(encoded[it.key()], (*it)["default"]) << what << "." << it.key();
    }
}

TEST(ProtocolSchema, DefaultsMatchTheDecoders) {
    for (const ClientMessage& m : test::clientSamples()) {
        const std::string def = "client_" + std::string(typeOf(m));
        const json small = minimal(json::parse(encodeClientMessage(m)), schema()["$defs"][def]);
        auto decoded = decodeClientMessage(small.dump());
        ASSERT_TRUE(decoded) << small.dump() << ": " << decoded.error().message;
        expectDefaults(json::parse(encodeClientMessage(decoded->message)), small,
                       schema()["$defs"][def], def);
    }
    for (const ServerMessage& m : test::serverSamples()) {
        const std::string def = "server_" + std::string(typeOf(m));
        const json small = minimal(json::parse(encodeServerMessage(m)), schema()["$defs"][def]);
        auto decoded = decodeServerMessage(small.dump());
        ASSERT_TRUE(decoded) << small.dump() << ": " << decoded.error().message;
        expectDefaults(json::parse(encodeServerMessage(decoded->message)), small,
                       schema()["$defs"][def], def);
    }
}

TEST(ProtocolSchema, LimitDefaultsMatchTheCode) {
    Welcome welcome;
    welcome.sessionId = "s";
    const json limits = json::parse(encodeServerMessage(welcome))["capabilities"]["limits"];
    const json& props = schema()["$defs"]["Limits"]["properties"];
    EXPECT_EQ(limits.size(), props.size());
    for (auto it = props.begin(); it != props.end(); ++it) {
        ASSERT_TRUE(limits.contains(it.key())) << it.key();
        EXPECT_EQ(limits[it.key()], (*it)["default"]) << it.key();
    }
    // The viewport range of set_viewport is the default limit.
    EXPECT_EQ(schema()["$defs"]["client_set_viewport"]["properties"]["width"]["maximum"],
              Limits{}.maxViewport);
    EXPECT_EQ(schema()["$defs"]["client_set_tf"]["properties"]["points"]["maxItems"],
              Limits{}.maxTfPoints);
}

std::uint64_t readField(std::span<const std::uint8_t> bytes, std::size_t offset, std::size_t size) {
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < size; ++i) v |= std::uint64_t{bytes[offset + i]} << (8 * i);
    return v;
}

std::size_t fieldSize(const std::string& type) {
    const std::map<std::string, std::size_t> sizes = {
        {"u8", 1}, {"u16", 2}, {"u32", 4}, {"u64", 8}, {"bytes4", 4}};
    return sizes.at(type);
}

void expectLayout(const json& layout, std::span<const std::uint8_t> bytes,
                  const std::map<std::string, std::uint64_t>& expected, std::size_t size) {
    EXPECT_EQ(layout["size"], size);
    EXPECT_EQ(layout["littleEndian"], true);
    std::size_t next = 0;
    std::set<std::string> names;
    for (const json& f : layout["fields"]) {
        const std::string name = f["name"];
        const std::size_t offset = f["offset"];
        const std::size_t width = fieldSize(f["type"]);
        EXPECT_EQ(offset, next) << name << ": fields must be contiguous";
        next = offset + width;
        names.insert(name);
        if (name == "reserved") continue;
        ASSERT_TRUE(expected.count(name)) << "schema field " << name << " unknown to the test";
        EXPECT_EQ(readField(bytes, offset, width), expected.at(name)) << name;
    }
    EXPECT_EQ(next, size);
    for (const auto& [name, value] : expected) EXPECT_TRUE(names.count(name)) << name;
}

TEST(ProtocolSchema, FrameHeaderLayoutMatchesTheEncoder) {
    FrameHeader h;
    h.frameId = 0x11121314;
    h.inputSeq = 0x21222324;
    h.width = 0x0301;
    h.height = 0x0202;
    h.encoding = Encoding::Png;
    h.flags = 0x1B;
    h.pass = 0x0102;
    h.renderUs = 0x31323334;
    h.encodeUs = 0x41424344;
    h.checksum = 0x51525354;
    h.payloadSize = 0x00616263;
    h.passCount = 0x0703;
    h.headerSize = FRAME_HEADER_VIEWS_SIZE;
    h.viewId = 0x0804;
    const auto bytes = encodeFrameHeader(h);
    const std::map<std::string, std::uint64_t> expected = {
        {"magic", 0x4653424F},  // "OBSF" read little-endian
        {"version", PROTOCOL_VERSION},
        {"header_size", FRAME_HEADER_VIEWS_SIZE},
        {"frame_id", h.frameId},
        {"input_seq", h.inputSeq},
        {"width", h.width},
        {"height", h.height},
        {"encoding", 2},
        {"flags", h.flags},
        {"pass", h.pass},
        {"render_us", h.renderUs},
        {"encode_us", h.encodeUs},
        {"checksum", h.checksum},
        {"payload_size", h.payloadSize},
        {"pass_count", h.passCount},
        {"view_id", h.viewId}};
    expectLayout(schema()["x-binary"]["frameHeader"], bytes, expected, FRAME_HEADER_VIEWS_SIZE);
}

TEST(ProtocolSchema, UploadChunkLayoutMatchesTheEncoder) {
    const UploadChunk chunk{0x01020304, 0x11121314, 0x2122232425262728ull, {9, 9, 9}};
    const auto bytes = encodeUploadChunkFrame(chunk);
    const std::map<std::string, std::uint64_t> expected = {
        {"magic", 0x5553424F},  // "OBSU"
        {"version", PROTOCOL_VERSION},
        {"header_size", UPLOAD_CHUNK_HEADER_SIZE},
        {"seq", chunk.seq},
        {"upload_id", chunk.uploadId},
        {"offset", chunk.offset},
        {"size", 3}};
    expectLayout(schema()["x-binary"]["uploadChunkHeader"], bytes, expected,
                 UPLOAD_CHUNK_HEADER_SIZE);
}

TEST(ProtocolSpec, DocumentsEveryMessageErrorCodeAndLimit) {
    const std::string spec = readFile(OBSCURA_PROTOCOL_SPEC);
    for (std::string_view type : clientMessageTypes())
        EXPECT_NE(spec.find("#### `" + std::string(type) + "`"), std::string::npos) << type;
    for (std::string_view type : serverMessageTypes())
        EXPECT_NE(spec.find("#### `" + std::string(type) + "`"), std::string::npos) << type;
    for (ErrorCode c : allErrorCodes())
        EXPECT_NE(spec.find("`" + std::string(toString(c)) + "`"), std::string::npos)
            << toString(c);
    for (auto it = schema()["$defs"]["Limits"]["properties"].begin();
         it != schema()["$defs"]["Limits"]["properties"].end(); ++it)
        EXPECT_NE(spec.find("`" + it.key() + "`"), std::string::npos) << it.key();
}

}  // namespace
}  // namespace obscura::protocol
