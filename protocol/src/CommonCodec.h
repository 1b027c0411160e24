#pragma once
// JSON forms of the value types both directions share.
#include <nlohmann/json.hpp>

#include "JsonReader.h"
#include "obscura/protocol/Limits.h"
#include "obscura/protocol/Types.h"

namespace obscura::protocol::detail {

// Most bins a dataset histogram may have.
inline constexpr std::size_t MAX_HISTOGRAM_BINS = 4096;

nlohmann::json encodeDatasetInfo(const DatasetInfo& info);
DatasetInfo decodeDatasetInfo(ObjectReader& reader);

// Every limit is optional on decode: a server omitting one means the default.
nlohmann::json encodeLimits(const Limits& limits);
Limits decodeLimits(ObjectReader& reader);

// set_tf's body, {domain, points}: set_tf itself and each preset's
// transfer_function. Decoding checks the point count against max_tf_points,
// the ranges (normalized values in [0,1], rgba in [0,1]) and the order.
void encodeTransferFunction(TfDomain domain, const std::vector<TfPoint>& points,
                            nlohmann::json& out);
void decodeTransferFunction(ObjectReader& reader, TfDomain& domain, std::vector<TfPoint>& points);

// Vector checks of the decoders (camera, slice-view normals and axes).
double vectorLength(const Vec3& v);
Vec3 crossProduct(const Vec3& a, const Vec3& b);
// bad_value at `path` for a vector shorter than 1e-9.
void requireNonZero(const Vec3& v, const std::string& path);

template <typename E>
std::string enumName(E value) {
    return std::string(toString(value));
}

}  // namespace obscura::protocol::detail
