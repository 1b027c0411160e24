#include "SchemaSubsetValidator.h"

#include <cmath>
#include <regex>
#include <set>
#include <stdexcept>

namespace obscura::protocol::test {
namespace {

bool hasType(const nlohmann::json& v, const std::string& type) {
    if (type == "object") return v.is_object();
    if (type == "array") return v.is_array();
    if (type == "string") return v.is_string();
    if (type == "boolean") return v.is_boolean();
    if (type == "null") return v.is_null();
    if (type == "number") return v.is_number();
    if (type == "integer")
        return v.is_number_integer() ||
               (v.is_number_float() && v.get<double>() == std::floor(v.get<double>()));
    return false;
}

// Compares integers exactly (u64 maxima do not fit a double), mixing signed
// and unsigned representations of the same value correctly.
bool less(const nlohmann::json& a, const nlohmann::json& b) {
    if (a.is_number_float() || b.is_number_float()) return a.get<double>() < b.get<double>();
    const bool aNegative = !a.is_number_unsigned() && a.get<std::int64_t>() < 0;
    const bool bNegative = !b.is_number_unsigned() && b.get<std::int64_t>() < 0;
    if (aNegative != bNegative) return aNegative;
    if (aNegative) return a.get<std::int64_t>() < b.get<std::int64_t>();
    return a.get<std::uint64_t>() < b.get<std::uint64_t>();
}

const std::set<std::string> SUPPORTED = {
    "$ref", "type", "const", "enum", "minimum", "maximum", "exclusiveMinimum", "minLength",
    "maxLength", "pattern", "items", "minItems", "maxItems", "properties", "required",
    "additionalProperties", "oneOf", "anyOf",
    // annotations
    "description", "default", "title", "$schema", "$id", "$defs", "x-protocolVersion", "x-binary"};

}  // namespace

const nlohmann::json& SchemaSubsetValidator::resolve(const std::string& ref) const {
    const std::string prefix = "#/$defs/";
    if (ref.rfind(prefix, 0) != 0) throw std::runtime_error("unsupported $ref " + ref);
    return mRoot.at("$defs").at(ref.substr(prefix.size()));
}

std::vector<std::string> SchemaSubsetValidator::validate(const nlohmann::json& instance,
                                                         const nlohmann::json& schema) const {
    std::vector<std::string> errors;
    check(instance, schema, "", errors);
    return errors;
}

void SchemaSubsetValidator::check(const nlohmann::json& v, const nlohmann::json& s,
                                  const std::string& path, std::vector<std::string>& errors) const {
    const auto err = [&](const std::string& what) { errors.push_back(path + ": " + what); };
    for (auto it = s.begin(); it != s.end(); ++it)
        if (!SUPPORTED.count(it.key())) err("schema keyword '" + it.key() + "' unsupported");
    if (s.contains("$ref")) check(v, resolve(s["$ref"]), path, errors);
    if (s.contains("type")) {
        bool ok = false;
        if (s["type"].is_array()) {
            for (const auto& t : s["type"]) ok = ok || hasType(v, t);
        } else {
            ok = hasType(v, s["type"]);
        }
        if (!ok) return err("is not of type " + s["type"].dump());
    }
    if (s.contains("const") && v != s["const"]) err("is not " + s["const"].dump());
    if (s.contains("enum")) {
        bool found = false;
        for (const auto& e : s["enum"]) found = found || e == v;
        if (!found) err(v.dump() + " is not in " + s["enum"].dump());
    }
    if (v.is_number()) {
        if (s.contains("minimum") && less(v, s["minimum"])) err("below minimum");
        if (s.contains("maximum") && less(s["maximum"], v)) err("above maximum");
        if (s.contains("exclusiveMinimum") && !less(s["exclusiveMinimum"], v))
            err("not above exclusiveMinimum");
    }
    if (v.is_string()) {
        const auto& str = v.get_ref<const std::string&>();
        if (s.contains("minLength") && str.size() < s["minLength"].get<std::size_t>())
            err("shorter than minLength");
        if (s.contains("maxLength") && str.size() > s["maxLength"].get<std::size_t>())
            err("longer than maxLength");
        if (s.contains("pattern") &&
            !std::regex_search(str, std::regex(s["pattern"].get<std::string>())))
            err("does not match " + s["pattern"].get<std::string>());
    }
    if (v.is_array()) {
        if (s.contains("minItems") && v.size() < s["minItems"].get<std::size_t>())
            err("too few items");
        if (s.contains("maxItems") && v.size() > s["maxItems"].get<std::size_t>())
            err("too many items");
        if (s.contains("items"))
            for (std::size_t i = 0; i < v.size(); ++i)
                check(v[i], s["items"], path + "[" + std::to_string(i) + "]", errors);
    }
    if (v.is_object()) {
        if (s.contains("required"))
            for (const auto& r : s["required"])
                if (!v.contains(r.get<std::string>()))
                    err("missing required '" + r.get<std::string>() + "'");
        if (s.contains("properties")) {
            const auto& props = s["properties"];
            const bool open = s.contains("additionalProperties")
                                  ? s["additionalProperties"].get<bool>()
                                  : !mStrict;
            for (auto it = v.begin(); it != v.end(); ++it) {
                const std::string sub = path.empty() ? it.key() : path + "." + it.key();
                if (props.contains(it.key()))
                    check(it.value(), props[it.key()], sub, errors);
                else if (!open)
                    errors.push_back(sub + ": not in the schema");
            }
        }
    }
    for (const char* key : {"oneOf", "anyOf"}) {
        if (!s.contains(key)) continue;
        std::size_t matches = 0;
        for (const auto& option : s[key]) {
            std::vector<std::string> sub;
            check(v, option, path, sub);
            if (sub.empty()) ++matches;
        }
        if (std::string(key) == "oneOf" ? matches != 1 : matches == 0)
            err(std::string(key) + " matched " + std::to_string(matches) + " alternatives");
    }
}

}  // namespace obscura::protocol::test
