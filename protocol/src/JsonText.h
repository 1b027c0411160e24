#pragma once
// Text -> JSON document with the checks that come before any field: size,
// nesting depth and syntax. Throws DecodeFailure (see JsonReader.h).
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "obscura/protocol/Limits.h"

namespace obscura::protocol::detail {

nlohmann::json parseJsonText(std::string_view text, const Limits& limits);

// The document's seq if it is a uint32, for naming a refused message in the
// error reply even when something else in it is wrong.
std::optional<std::uint32_t> peekSeq(const nlohmann::json& document);

// Compact text; invalid UTF-8 in strings is replaced rather than throwing, so
// encoding never fails.
std::string dumpJson(const nlohmann::json& document);

}  // namespace obscura::protocol::detail
