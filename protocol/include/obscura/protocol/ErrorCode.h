#pragma once
// Error codes with stable wire names. Codes are only ever added, never
// renamed or renumbered; a peer receiving a name it does not know treats it
// as INTERNAL (PROTOCOL.md "Error codes").
#include <optional>
#include <span>
#include <string_view>

namespace obscura::protocol {

enum class ErrorCode {
    MalformedJson,       // "malformed_json": not JSON, or not a JSON object
    UnknownType,         // "unknown_type": `type` names no message of this version
    MissingField,        // "missing_field": a required field is absent
    BadValue,            // "bad_value": wrong JSON type, NaN/Inf, bad enum, inconsistent values
    OutOfRange,          // "out_of_range": a number outside its documented range
    TooLarge,            // "too_large": message, upload, string or array over its limit
    UnsupportedVersion,  // "unsupported_version": no common protocol version
    Unauthorized,        // "unauthorized": auth missing or refused
    NotFound,            // "not_found": unknown dataset, method, session, upload or task
    RateLimited,         // "rate_limited": inputs faster than limits.max_input_rate
    BadState,            // "bad_state": valid message at the wrong time (e.g. before hello)
    Unsupported,         // "unsupported": valid but not offered by this server
    Internal,            // "internal": a server-side failure
};

std::string_view toString(ErrorCode code);
std::optional<ErrorCode> errorCodeFromString(std::string_view name);
// Every code, for documentation and schema consistency tests.
std::span<const ErrorCode> allErrorCodes();

}  // namespace obscura::protocol
