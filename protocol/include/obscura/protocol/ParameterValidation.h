#pragma once
// Checks set_method parameters against a method's parameter schema, the JSON
// array the renderer publishes in welcome.capabilities.methods[i].parameters:
//   [{"name", "type": float|int|bool|color|enum, "min", "max", "default",
//     "choices", "help"}]
// In the protocol library so the server (before touching the renderer) and
// clients (before sending, e.g. to grey out a UI control) apply one rule set.
#include <string_view>

#include <nlohmann/json.hpp>

#include "obscura/protocol/ClientMessages.h"
#include "obscura/protocol/Expected.h"

namespace obscura::protocol {

// Returns the parameters completed with the schema's defaults. Errors name
// the field as "parameters.<name>" (or "parameters.<name>[i]" for a colour
// component): unknown parameters, wrong JSON types, NaN, out-of-range values,
// non-integral ints and enum values outside `choices` are refused. A broken
// schema gives code internal with a field under "schema".
Expected<nlohmann::json> validateMethodParameters(const nlohmann::json& schema,
                                                  const nlohmann::json& parameters);

// Finds message.name in a capabilities.methods array (not_found, field
// "name") and validates its parameters.
Expected<nlohmann::json> validateSetMethod(const nlohmann::json& methods, const SetMethod& message);

}  // namespace obscura::protocol
