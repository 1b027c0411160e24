#pragma once
// Field readers the JSON decoders are built from. Internally a failed check
// throws DecodeFailure so a decoder reads field after field without testing
// each; the public decode functions catch it and return Expected, so no
// exception leaves the library.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "obscura/protocol/DecodeError.h"
#include "obscura/protocol/Limits.h"
#include "obscura/protocol/Types.h"

namespace obscura::protocol::detail {

using nlohmann::json;

struct DecodeFailure {
    DecodeError error;
};

[[noreturn]] void fail(ErrorCode code, std::string field, std::string message);

std::string memberPath(std::string_view base, std::string_view key);
std::string indexPath(std::string_view base, std::size_t index);

// Largest magnitude accepted for coordinates and other unbounded reals: keeps
// products and squares finite in double and float arithmetic downstream.
inline constexpr double MAX_COORDINATE = 1e6;

// Readers of one value; `path` names it in errors.
double readNumber(const json& value, const std::string& path, double min, double max);
std::uint64_t readUnsigned(const json& value, const std::string& path, std::uint64_t min,
                           std::uint64_t max);
bool readBool(const json& value, const std::string& path);
std::string readString(const json& value, const std::string& path, std::size_t maxBytes,
                       bool allowEmpty);
const json& readArray(const json& value, const std::string& path, std::size_t minItems,
                      std::size_t maxItems);

template <std::size_t N>
std::array<double, N> readNumbers(const json& value, const std::string& path, double min,
                                  double max) {
    const json& array = readArray(value, path, N, N);
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = readNumber(array[i], indexPath(path, i), min, max);
    return out;
}

template <typename E>
E readEnum(const json& value, const std::string& path) {
    if (!value.is_string()) fail(ErrorCode::BadValue, path, "must be a string");
    const auto& text = value.get_ref<const std::string&>();
    if (auto v = enumFromString<E>(text)) return *v;
    std::string names;
    for (const auto& [e, name] : EnumNames<E>::VALUES)
        names += (names.empty() ? "" : ", ") + std::string(name);
    fail(ErrorCode::BadValue, path, "must be one of: " + names);
}

// Reads the members of one JSON object and remembers which it consumed, so
// finish() can list the rest as unknown fields. A member whose value is null
// counts as absent.
class ObjectReader {
  public:
    ObjectReader(const json& value, std::string path, std::vector<std::string>& unknownFields,
                 const Limits& limits);

    const Limits& limits() const { return mLimits; }
    std::string path(std::string_view key) const { return memberPath(mPath, key); }

    // The member, or null when absent; marks it known either way.
    const json* find(std::string_view key);
    const json& require(std::string_view key);
    bool has(std::string_view key) const;

    double number(std::string_view key, double min, double max);
    double number(std::string_view key, double min, double max, double fallback);
    std::uint64_t unsignedInt(std::string_view key, std::uint64_t min, std::uint64_t max);
    std::uint64_t unsignedInt(std::string_view key, std::uint64_t min, std::uint64_t max,
                              std::uint64_t fallback);
    std::uint32_t u32(std::string_view key, std::uint32_t min = 0,
                      std::uint32_t max = std::numeric_limits<std::uint32_t>::max());
    std::uint32_t u32(std::string_view key, std::uint32_t min, std::uint32_t max,
                      std::uint32_t fallback);
    bool boolean(std::string_view key);
    bool boolean(std::string_view key, bool fallback);
    // Strings are limited to limits.maxStringBytes.
    std::string string(std::string_view key, bool allowEmpty = false);
    std::string string(std::string_view key, bool allowEmpty, std::string fallback);
    Vec3 vec3(std::string_view key, double min, double max);
    Vec3 vec3(std::string_view key, double min, double max, Vec3 fallback);

    template <typename E>
    E enumeration(std::string_view key) {
        return readEnum<E>(require(key), path(key));
    }
    template <typename E>
    E enumeration(std::string_view key, E fallback) {
        const json* v = find(key);
        return v ? readEnum<E>(*v, path(key)) : fallback;
    }

    ObjectReader object(std::string_view key);
    // A reader for some other object (e.g. an array element) that reports its
    // unknown fields to the same list.
    ObjectReader nested(const json& value, std::string path) const;

    // Records a value this version does not know (e.g. a newer enum name).
    void reportUnknown(std::string path) { mUnknownFields.push_back(std::move(path)); }

    // Records the members never asked for as unknown fields.
    void finish();

  private:
    const json& mValue;
    std::string mPath;
    std::vector<std::string>& mUnknownFields;
    const Limits& mLimits;
    std::vector<std::string> mKnown;
};

}  // namespace obscura::protocol::detail
