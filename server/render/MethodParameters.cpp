#include "obscura/render/MethodParameters.h"

#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

#include "obscura/util/Check.h"

namespace obscura {
namespace {

const char* typeName(ParameterType type) {
    switch (type) {
        case ParameterType::Float:
            return "float";
        case ParameterType::Int:
            return "int";
        case ParameterType::Bool:
            return "bool";
        case ParameterType::Color:
            return "color";
        case ParameterType::Enum:
            return "enum";
    }
    return "?";
}

const ParameterSpec* findSpec(const std::vector<ParameterSpec>& schema, std::string_view name) {
    for (const ParameterSpec& spec : schema)
        if (spec.name == name) return &spec;
    return nullptr;
}

std::string knownNames(const std::vector<ParameterSpec>& schema) {
    std::string names;
    for (const ParameterSpec& spec : schema) names += (names.empty() ? "" : ", ") + spec.name;
    return names.empty() ? "none" : names;
}

Status checkRange(const ParameterSpec& spec, const std::vector<double>& value) {
    const std::size_t expected = spec.type == ParameterType::Color ? 3 : 1;
    if (value.size() != expected)
        return makeError("parameter '" + spec.name + "' expects " + std::to_string(expected) +
                         " value(s)");
    for (double v : value) {
        if (!std::isfinite(v)) return makeError("parameter '" + spec.name + "' is not finite");
        if (spec.type == ParameterType::Enum) {
            if (v < 0 || v >= static_cast<double>(spec.choices.size()) || v != std::floor(v))
                return makeError("parameter '" + spec.name + "' has no choice " +
                                 std::to_string(v));
            continue;
        }
        if (spec.type == ParameterType::Bool) continue;
        if (spec.type == ParameterType::Int && v != std::floor(v))
            return makeError("parameter '" + spec.name + "' must be an integer");
        if (v < spec.min || v > spec.max) {
            std::ostringstream s;
            s << "parameter '" << spec.name << "' = " << v << " is outside [" << spec.min << ", "
              << spec.max << "]";
            return makeError(s.str());
        }
    }
    return {};
}

}  // namespace

nlohmann::json ParameterSpec::toJson() const {
    nlohmann::json j = {{"name", name}, {"type", typeName(type)}, {"help", help}};
    if (type == ParameterType::Float || type == ParameterType::Int ||
        type == ParameterType::Color) {
        j["min"] = min;
        j["max"] = max;
    }
    if (type == ParameterType::Color)
        j["default"] = defaultValue;
    else if (type == ParameterType::Bool)
        j["default"] = defaultValue.at(0) != 0.0;
    else if (type == ParameterType::Enum) {
        j["choices"] = choices;
        j["default"] = choices.at(static_cast<std::size_t>(defaultValue.at(0)));
    } else
        j["default"] = defaultValue.at(0);
    return j;
}

nlohmann::json schemaToJson(const std::vector<ParameterSpec>& schema) {
    nlohmann::json list = nlohmann::json::array();
    for (const ParameterSpec& spec : schema) list.push_back(spec.toJson());
    return list;
}

ParameterValues ParameterValues::defaults(const std::vector<ParameterSpec>& schema) {
    ParameterValues values;
    for (const ParameterSpec& spec : schema) values.mValues[spec.name] = spec.defaultValue;
    return values;
}

Status ParameterValues::setFromString(const std::vector<ParameterSpec>& schema,
                                      std::string_view assignment) {
    const auto eq = assignment.find('=');
    if (eq == std::string_view::npos || eq == 0)
        return makeError("parameter '" + std::string(assignment) + "' must be NAME=VALUE");
    const std::string_view name = assignment.substr(0, eq);
    const std::string text(assignment.substr(eq + 1));
    const ParameterSpec* spec = findSpec(schema, name);
    if (spec == nullptr)
        return makeError("unknown parameter '" + std::string(name) +
                         "' (known: " + knownNames(schema) + ")");
    std::vector<double> value;
    if (spec->type == ParameterType::Bool) {
        if (text == "true" || text == "1" || text == "on")
            value = {1.0};
        else if (text == "false" || text == "0" || text == "off")
            value = {0.0};
        else
            return makeError("parameter '" + spec->name + "' expects true or false");
    } else if (spec->type == ParameterType::Enum) {
        for (std::size_t i = 0; i < spec->choices.size(); ++i)
            if (spec->choices[i] == text) value = {static_cast<double>(i)};
        if (value.empty())
            return makeError("parameter '" + spec->name + "' has no choice '" + text + "'");
    } else {
        std::stringstream in(text);
        std::string token;
        while (std::getline(in, token, ',')) {
            char* end = nullptr;
            const double v = std::strtod(token.c_str(), &end);
            if (token.empty() || end != token.c_str() + token.size())
                return makeError("parameter '" + spec->name + "': '" + token + "' is not a number");
            value.push_back(v);
        }
    }
    if (Status s = checkRange(*spec, value); !s) return s;
    mValues[spec->name] = std::move(value);
    return {};
}

Status ParameterValues::setFromJson(const std::vector<ParameterSpec>& schema, std::string_view name,
                                    const nlohmann::json& json) {
    const ParameterSpec* spec = findSpec(schema, name);
    if (spec == nullptr)
        return makeError("unknown parameter '" + std::string(name) +
                         "' (known: " + knownNames(schema) + ")");
    std::vector<double> value;
    if (spec->type == ParameterType::Bool && json.is_boolean()) {
        value = {json.get<bool>() ? 1.0 : 0.0};
    } else if (spec->type == ParameterType::Enum && json.is_string()) {
        for (std::size_t i = 0; i < spec->choices.size(); ++i)
            if (spec->choices[i] == json.get<std::string>()) value = {static_cast<double>(i)};
        if (value.empty()) return makeError("parameter '" + spec->name + "' has no such choice");
    } else if (json.is_number() && spec->type != ParameterType::Color &&
               spec->type != ParameterType::Enum) {
        value = {json.get<double>()};
    } else if (json.is_array() && spec->type == ParameterType::Color) {
        for (const auto& v : json) {
            if (!v.is_number()) return makeError("parameter '" + spec->name + "' must be numbers");
            value.push_back(v.get<double>());
        }
    } else {
        return makeError("parameter '" + spec->name + "' expects a " + typeName(spec->type) +
                         " value");
    }
    if (Status s = checkRange(*spec, value); !s) return s;
    mValues[spec->name] = std::move(value);
    return {};
}

Status ParameterValues::set(const std::vector<ParameterSpec>& schema, std::string_view name,
                            std::vector<double> value) {
    const ParameterSpec* spec = findSpec(schema, name);
    if (spec == nullptr)
        return makeError("unknown parameter '" + std::string(name) +
                         "' (known: " + knownNames(schema) + ")");
    if (Status s = checkRange(*spec, value); !s) return s;
    mValues[spec->name] = std::move(value);
    return {};
}

double ParameterValues::number(std::string_view name) const {
    auto it = mValues.find(name);
    OBSCURA_CHECK(it != mValues.end() && !it->second.empty());
    return it->second.front();
}

std::optional<double> ParameterValues::numberIf(std::string_view name) const {
    auto it = mValues.find(name);
    if (it == mValues.end() || it->second.empty()) return std::nullopt;
    return it->second.front();
}

std::vector<double> ParameterValues::components(std::string_view name) const {
    auto it = mValues.find(name);
    OBSCURA_CHECK(it != mValues.end());
    return it->second;
}

}  // namespace obscura
