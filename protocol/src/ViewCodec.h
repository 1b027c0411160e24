#pragma once
// JSON forms of the slice-view and measurement messages (PROTOCOL.md "Slice
// views"). Declared in obscura::protocol so the codecs' generic dispatch
// finds them by argument-dependent lookup beside their own overloads.
#include <nlohmann/json.hpp>

#include "JsonReader.h"
#include "obscura/protocol/ClientMessages.h"
#include "obscura/protocol/ServerMessages.h"

namespace obscura::protocol {

void decodeBody(detail::ObjectReader& r, SetView& m);
void decodeBody(detail::ObjectReader& r, RemoveView& m);
void decodeBody(detail::ObjectReader& r, Measure& m);
void encodeBody(const SetView& m, nlohmann::json& j);
void encodeBody(const RemoveView& m, nlohmann::json& j);
void encodeBody(const Measure& m, nlohmann::json& j);

void decodeBody(detail::ObjectReader& r, ViewStateMessage& m);
void decodeBody(detail::ObjectReader& r, ViewRemoved& m);
void decodeBody(detail::ObjectReader& r, Measurement& m);
void encodeBody(const ViewStateMessage& m, nlohmann::json& j);
void encodeBody(const ViewRemoved& m, nlohmann::json& j);
void encodeBody(const Measurement& m, nlohmann::json& j);

// A view name field: 1..32 of [a-z0-9_-].
std::string viewNameField(detail::ObjectReader& r, std::string_view key);

}  // namespace obscura::protocol
