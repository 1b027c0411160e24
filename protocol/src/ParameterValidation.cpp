#include "obscura/protocol/ParameterValidation.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace obscura::protocol {
namespace {

using nlohmann::json;

DecodeError fieldError(ErrorCode code, std::string field, std::string message) {
    return DecodeError{code, std::move(field), std::move(message), std::nullopt};
}

double bound(const json& spec, const char* key, double fallback) {
    const auto it = spec.find(key);
    return it != spec.end() && it->is_number() ? it->get<double>() : fallback;
}

std::string rangeText(double lo, double hi) {
    std::ostringstream s;
    s << "[" << lo << ", " << hi << "]";
    return s.str();
}

// Checks one number against a float/int/color spec; empty string when fine.
Expected<void> checkNumber(const json& value, const json& spec, const std::string& path,
                           bool integral) {
    if (!value.is_number()) return fieldError(ErrorCode::BadValue, path, "must be a number");
    const double v = value.get<double>();
    if (!std::isfinite(v)) return fieldError(ErrorCode::BadValue, path, "must be finite");
    if (integral && v != std::floor(v))
        return fieldError(ErrorCode::BadValue, path, "must be an integer");
    const double lo = bound(spec, "min", -std::numeric_limits<double>::max());
    const double hi = bound(spec, "max", std::numeric_limits<double>::max());
    if (v < lo || v > hi)
        return fieldError(ErrorCode::OutOfRange, path, "must be in " + rangeText(lo, hi));
    return {};
}

// The value to store for one parameter, normalised (bools as booleans).
Expected<json> checkValue(const json& value, const json& spec, const std::string& path) {
    const std::string type = spec.at("type").get<std::string>();
    if (type == "float" || type == "int") {
        if (auto s = checkNumber(value, spec, path, type == "int"); !s) return s.error();
        return value;
    }
    if (type == "bool") {
        if (value.is_boolean()) return value;
        // The renderer's own parser takes 0/1 too; so do we, and normalise.
        if (value.is_number() && (value.get<double>() == 0.0 || value.get<double>() == 1.0))
            return json(value.get<double>() != 0.0);
        return fieldError(ErrorCode::BadValue, path, "must be true or false");
    }
    if (type == "color") {
        if (!value.is_array() || value.size() != 3)
            return fieldError(ErrorCode::BadValue, path, "must be an array of 3 numbers");
        for (std::size_t i = 0; i < 3; ++i)
            if (auto s = checkNumber(value[i], spec, path + "[" + std::to_string(i) + "]", false);
                !s)
                return s.error();
        return value;
    }
    if (type == "enum") {
        if (!value.is_string()) return fieldError(ErrorCode::BadValue, path, "must be a string");
        const auto choices = spec.find("choices");
        if (choices != spec.end() && choices->is_array())
            for (const json& c : *choices)
                if (c == value) return value;
        return fieldError(ErrorCode::BadValue, path, "is not one of the method's choices");
    }
    // A type newer than this library: the renderer checks it.
    return value;
}

}  // namespace

Expected<json> validateMethodParameters(const json& schema, const json& parameters) {
    if (!schema.is_array())
        return fieldError(ErrorCode::Internal, "schema", "parameter schema must be an array");
    for (std::size_t i = 0; i < schema.size(); ++i) {
        const json& spec = schema[i];
        const auto name = spec.is_object() ? spec.find("name") : spec.end();
        const auto type = spec.is_object() ? spec.find("type") : spec.end();
        if (!spec.is_object() || name == spec.end() || !name->is_string() || type == spec.end() ||
            !type->is_string())
            return fieldError(ErrorCode::Internal, "schema[" + std::to_string(i) + "]",
                              "parameter spec needs a string name and type");
    }
    if (!parameters.is_object())
        return fieldError(ErrorCode::BadValue, "parameters", "must be an object");

    json complete = json::object();
    for (auto it = parameters.begin(); it != parameters.end(); ++it) {
        const std::string path = "parameters." + it.key();
        const json* spec = nullptr;
        std::string known;
        for (const json& s : schema) {
            if (s["name"] == it.key()) spec = &s;
            known += (known.empty() ? "" : ", ") + s["name"].get<std::string>();
        }
        if (spec == nullptr)
            return fieldError(
                ErrorCode::BadValue, path,
                "unknown parameter (known: " + (known.empty() ? "none" : known) + ")");
        auto value = checkValue(it.value(), *spec, path);
        if (!value) return value.error();
        complete[it.key()] = std::move(*value);
    }
    for (const json& spec : schema) {
        const std::string& name = spec["name"].get_ref<const std::string&>();
        const auto def = spec.find("default");
        if (!complete.contains(name) && def != spec.end()) complete[name] = *def;
    }
    return complete;
}

Expected<json> validateSetMethod(const json& methods, const SetMethod& message) {
    if (methods.is_array())
        for (const json& method : methods) {
            if (!method.is_object()) continue;
            const auto name = method.find("name");
            if (name == method.end() || *name != message.name) continue;
            const auto schema = method.find("parameters");
            return validateMethodParameters(schema != method.end() ? *schema : json::array(),
                                            message.parameters);
        }
    return fieldError(ErrorCode::NotFound, "name", "no method '" + message.name + "'");
}

}  // namespace obscura::protocol
