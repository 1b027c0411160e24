#include "JsonText.h"

#include <cstddef>

#include "JsonReader.h"

namespace obscura::protocol::detail {
namespace {

// Depth of nested arrays/objects, outside strings. nlohmann's parser is not
// recursive, but deeply nested documents still cost memory per level and
// nothing legitimate nests deeper than a few levels.
std::size_t nestingDepth(std::string_view text, std::size_t stopAbove) {
    std::size_t depth = 0;
    std::size_t maxDepth = 0;
    bool inString = false;
    bool escaped = false;
    for (const char c : text) {
        if (inString) {
            if (escaped)
                escaped = false;
            else if (c == '\\')
                escaped = true;
            else if (c == '"')
                inString = false;
            continue;
        }
        if (c == '"')
            inString = true;
        else if (c == '[' || c == '{') {
            if (++depth > maxDepth) maxDepth = depth;
            if (maxDepth > stopAbove) return maxDepth;
        } else if ((c == ']' || c == '}') && depth > 0)
            --depth;
    }
    return maxDepth;
}

}  // namespace

nlohmann::json parseJsonText(std::string_view text, const Limits& limits) {
    if (text.size() > limits.maxMessageBytes)
        fail(ErrorCode::TooLarge, "",
             "message of " + std::to_string(text.size()) + " bytes exceeds the limit of " +
                 std::to_string(limits.maxMessageBytes));
    if (nestingDepth(text, limits.maxJsonDepth) > limits.maxJsonDepth)
        fail(ErrorCode::TooLarge, "",
             "JSON nesting exceeds depth " + std::to_string(limits.maxJsonDepth));
    // The last member name seen, to name the field when a number overflows.
    std::string lastKey;
    const auto track = [&lastKey](int, nlohmann::json::parse_event_t event,
                                  nlohmann::json& parsed) {
        if (event == nlohmann::json::parse_event_t::key) lastKey = parsed.get<std::string>();
        return true;
    };
    try {
        return nlohmann::json::parse(text.begin(), text.end(), track);
    } catch (const nlohmann::json::parse_error& e) {
        fail(ErrorCode::MalformedJson, "", "invalid JSON at byte " + std::to_string(e.byte));
    } catch (const nlohmann::json::out_of_range&) {
        // A number too large for a double (1e999) is well-formed JSON that
        // nlohmann refuses to represent (error 406): a value problem, not syntax.
        fail(ErrorCode::OutOfRange, lastKey, "number overflows a double");
    }
}

std::optional<std::uint32_t> peekSeq(const nlohmann::json& document) {
    if (!document.is_object()) return std::nullopt;
    const auto it = document.find("seq");
    if (it == document.end() || !it->is_number_unsigned()) return std::nullopt;
    const auto v = it->get<std::uint64_t>();
    if (v > 0xFFFFFFFFu) return std::nullopt;
    return static_cast<std::uint32_t>(v);
}

std::string dumpJson(const nlohmann::json& document) {
    return document.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace obscura::protocol::detail
