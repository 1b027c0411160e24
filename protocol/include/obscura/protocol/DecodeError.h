#pragma once
// Why a message was refused: a code, the offending field as a path
// ("eye[1]", "parameters.radius", "points[2].rgba[3]"; empty for the whole
// message), a human-readable message and, when it could be read, the seq of
// the refused input so the server's `error` reply can name it.
#include <cstdint>
#include <optional>
#include <string>

#include "obscura/protocol/ErrorCode.h"

namespace obscura::protocol {

struct DecodeError {
    ErrorCode code = ErrorCode::Internal;
    std::string field;
    std::string message;
    std::optional<std::uint32_t> seq;

    bool operator==(const DecodeError&) const = default;
};

}  // namespace obscura::protocol
