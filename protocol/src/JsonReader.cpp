#include "JsonReader.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace obscura::protocol::detail {
namespace {

std::string describeRange(double min, double max) {
    std::ostringstream s;
    s << "[" << min << ", " << max << "]";
    return s.str();
}

}  // namespace

void fail(ErrorCode code, std::string field, std::string message) {
    throw DecodeFailure{DecodeError{code, std::move(field), std::move(message), std::nullopt}};
}

std::string memberPath(std::string_view base, std::string_view key) {
    if (base.empty()) return std::string(key);
    std::string path(base);
    path += '.';
    path += key;
    return path;
}

std::string indexPath(std::string_view base, std::size_t index) {
    return std::string(base) + "[" + std::to_string(index) + "]";
}

double readNumber(const json& value, const std::string& path, double min, double max) {
    if (!value.is_number()) fail(ErrorCode::BadValue, path, "must be a number");
    const double v = value.get<double>();
    // JSON has no NaN/Inf literals, but a value can still overflow to Inf in
    // some parsers and be forwarded; refuse it here too.
    if (!std::isfinite(v)) fail(ErrorCode::BadValue, path, "must be finite");
    if (v < min || v > max)
        fail(ErrorCode::OutOfRange, path, "must be in " + describeRange(min, max));
    return v;
}

std::uint64_t readUnsigned(const json& value, const std::string& path, std::uint64_t min,
                           std::uint64_t max) {
    if (!value.is_number()) fail(ErrorCode::BadValue, path, "must be an integer");
    std::uint64_t v = 0;
    if (value.is_number_unsigned()) {
        v = value.get<std::uint64_t>();
    } else if (value.is_number_integer()) {
        if (value.get<std::int64_t>() < 0)
            fail(ErrorCode::OutOfRange, path,
                 "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
        v = static_cast<std::uint64_t>(value.get<std::int64_t>());
    } else {
        // Integral floats (5.0, 1e3) are accepted: some encoders emit them.
        const double d = value.get<double>();
        if (!std::isfinite(d)) fail(ErrorCode::BadValue, path, "must be finite");
        if (d != std::floor(d)) fail(ErrorCode::BadValue, path, "must be an integer");
        // 2^64 as a double; anything at or above it cannot be converted.
        if (d < 0 || d >= 18446744073709551616.0)
            fail(ErrorCode::OutOfRange, path,
                 "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
        v = static_cast<std::uint64_t>(d);
    }
    if (v < min || v > max)
        fail(ErrorCode::OutOfRange, path,
             "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
    return v;
}

bool readBool(const json& value, const std::string& path) {
    if (!value.is_boolean()) fail(ErrorCode::BadValue, path, "must be true or false");
    return value.get<bool>();
}

std::string readString(const json& value, const std::string& path, std::size_t maxBytes,
                       bool allowEmpty) {
    if (!value.is_string()) fail(ErrorCode::BadValue, path, "must be a string");
    const auto& s = value.get_ref<const std::string&>();
    if (s.empty() && !allowEmpty) fail(ErrorCode::BadValue, path, "must not be empty");
    if (s.size() > maxBytes)
        fail(ErrorCode::TooLarge, path, "must be at most " + std::to_string(maxBytes) + " bytes");
    return s;
}

const json& readArray(const json& value, const std::string& path, std::size_t minItems,
                      std::size_t maxItems) {
    if (!value.is_array()) fail(ErrorCode::BadValue, path, "must be an array");
    if (value.size() > maxItems)
        fail(minItems == maxItems ? ErrorCode::BadValue : ErrorCode::TooLarge, path,
             minItems == maxItems ? "must have " + std::to_string(minItems) + " elements"
                                  : "must have at most " + std::to_string(maxItems) + " elements");
    if (value.size() < minItems)
        fail(ErrorCode::BadValue, path,
             minItems == maxItems ? "must have " + std::to_string(minItems) + " elements"
                                  : "must have at least " + std::to_string(minItems) + " elements");
    return value;
}

ObjectReader::ObjectReader(const json& value, std::string path,
                           std::vector<std::string>& unknownFields, const Limits& limits)
    : mValue(value), mPath(std::move(path)), mUnknownFields(unknownFields), mLimits(limits) {
    if (!mValue.is_object())
        fail(ErrorCode::BadValue, mPath,
             mPath.empty() ? "message must be a JSON object" : "must be an object");
}

const json* ObjectReader::find(std::string_view key) {
    if (std::find(mKnown.begin(), mKnown.end(), key) == mKnown.end()) mKnown.emplace_back(key);
    const auto it = mValue.find(key);
    if (it == mValue.end() || it->is_null()) return nullptr;
    return &*it;
}

const json& ObjectReader::require(std::string_view key) {
    const json* v = find(key);
    if (v == nullptr) fail(ErrorCode::MissingField, path(key), "is required");
    return *v;
}

bool ObjectReader::has(std::string_view key) const {
    const auto it = mValue.find(key);
    return it != mValue.end() && !it->is_null();
}

double ObjectReader::number(std::string_view key, double min, double max) {
    return readNumber(require(key), path(key), min, max);
}

double ObjectReader::number(std::string_view key, double min, double max, double fallback) {
    const json* v = find(key);
    return v ? readNumber(*v, path(key), min, max) : fallback;
}

std::uint64_t ObjectReader::unsignedInt(std::string_view key, std::uint64_t min,
                                        std::uint64_t max) {
    return readUnsigned(require(key), path(key), min, max);
}

std::uint64_t ObjectReader::unsignedInt(std::string_view key, std::uint64_t min, std::uint64_t max,
                                        std::uint64_t fallback) {
    const json* v = find(key);
    return v ? readUnsigned(*v, path(key), min, max) : fallback;
}

std::uint32_t ObjectReader::u32(std::string_view key, std::uint32_t min, std::uint32_t max) {
    return static_cast<std::uint32_t>(unsignedInt(key, min, max));
}

std::uint32_t ObjectReader::u32(std::string_view key, std::uint32_t min, std::uint32_t max,
                                std::uint32_t fallback) {
    return static_cast<std::uint32_t>(unsignedInt(key, min, max, fallback));
}

bool ObjectReader::boolean(std::string_view key) {
    return readBool(require(key), path(key));
}

bool ObjectReader::boolean(std::string_view key, bool fallback) {
    const json* v = find(key);
    return v ? readBool(*v, path(key)) : fallback;
}

std::string ObjectReader::string(std::string_view key, bool allowEmpty) {
    return readString(require(key), path(key), mLimits.maxStringBytes, allowEmpty);
}

std::string ObjectReader::string(std::string_view key, bool allowEmpty, std::string fallback) {
    const json* v = find(key);
    return v ? readString(*v, path(key), mLimits.maxStringBytes, allowEmpty) : fallback;
}

Vec3 ObjectReader::vec3(std::string_view key, double min, double max) {
    return readNumbers<3>(require(key), path(key), min, max);
}

Vec3 ObjectReader::vec3(std::string_view key, double min, double max, Vec3 fallback) {
    const json* v = find(key);
    return v ? readNumbers<3>(*v, path(key), min, max) : fallback;
}

ObjectReader ObjectReader::object(std::string_view key) {
    return ObjectReader(require(key), path(key), mUnknownFields, mLimits);
}

ObjectReader ObjectReader::nested(const json& value, std::string path) const {
    return ObjectReader(value, std::move(path), mUnknownFields, mLimits);
}

void ObjectReader::finish() {
    for (auto it = mValue.begin(); it != mValue.end(); ++it)
        if (std::find(mKnown.begin(), mKnown.end(), it.key()) == mKnown.end())
            mUnknownFields.push_back(path(it.key()));
}

}  // namespace obscura::protocol::detail
