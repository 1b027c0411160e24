#include "obscura/protocol/ErrorCode.h"

#include <array>
#include <utility>

namespace obscura::protocol {
namespace {

// The wire names; PROTOCOL.md "Error codes" and the schema's ErrorCode enum
// list the same (checked by a test).
constexpr std::array<std::pair<ErrorCode, std::string_view>, 13> NAMES{{
    {ErrorCode::MalformedJson, "malformed_json"},
    {ErrorCode::UnknownType, "unknown_type"},
    {ErrorCode::MissingField, "missing_field"},
    {ErrorCode::BadValue, "bad_value"},
    {ErrorCode::OutOfRange, "out_of_range"},
    {ErrorCode::TooLarge, "too_large"},
    {ErrorCode::UnsupportedVersion, "unsupported_version"},
    {ErrorCode::Unauthorized, "unauthorized"},
    {ErrorCode::NotFound, "not_found"},
    {ErrorCode::RateLimited, "rate_limited"},
    {ErrorCode::BadState, "bad_state"},
    {ErrorCode::Unsupported, "unsupported"},
    {ErrorCode::Internal, "internal"},
}};

constexpr std::array<ErrorCode, NAMES.size()> codes() {
    std::array<ErrorCode, NAMES.size()> out{};
    for (std::size_t i = 0; i < NAMES.size(); ++i) out[i] = NAMES[i].first;
    return out;
}
constexpr std::array<ErrorCode, NAMES.size()> CODES = codes();

}  // namespace

std::string_view toString(ErrorCode code) {
    for (const auto& [c, name] : NAMES)
        if (c == code) return name;
    return "internal";
}

std::optional<ErrorCode> errorCodeFromString(std::string_view name) {
    for (const auto& [c, n] : NAMES)
        if (n == name) return c;
    return std::nullopt;
}

std::span<const ErrorCode> allErrorCodes() {
    return CODES;
}

}  // namespace obscura::protocol
