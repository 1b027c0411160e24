#pragma once
// Parameter schemas of render methods and validated parameter values. The
// schema is sent to clients so their UIs are generated, never hand-written.
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "obscura/util/Result.h"

namespace obscura {

enum class ParameterType { Float, Int, Bool, Color, Enum };

struct ParameterSpec {
    std::string name;
    ParameterType type = ParameterType::Float;
    double min = 0.0;  // Float/Int/Color components
    double max = 1.0;
    std::vector<double> defaultValue;  // 1 component, or 3 for Color
    std::vector<std::string> choices;  // Enum: value is the index
    std::string help;

    nlohmann::json toJson() const;
};

// Values keyed by parameter name; always complete after resolve().
class ParameterValues {
  public:
    // Defaults for every parameter of the schema.
    static ParameterValues defaults(const std::vector<ParameterSpec>& schema);

    // Parses "name=value" (value "0.3", "true", "1,0.5,0", or an enum choice)
    // against the schema; unknown names, NaN and out-of-range values fail.
    Status setFromString(const std::vector<ParameterSpec>& schema, std::string_view assignment);
    // Sets from JSON (number, bool, [r,g,b], or choice string) with the same checks.
    Status setFromJson(const std::vector<ParameterSpec>& schema, std::string_view name,
                       const nlohmann::json& value);

    // Sets already-parsed components with the same checks.
    Status set(const std::vector<ParameterSpec>& schema, std::string_view name,
               std::vector<double> value);

    double number(std::string_view name) const;  // Float, Int, Bool (0/1), Enum index
    // number(name) where the schema has the parameter (shared parameters
    // that only some methods list), else nothing.
    std::optional<double> numberIf(std::string_view name) const;
    bool flag(std::string_view name) const { return number(name) != 0.0; }
    std::vector<double> components(std::string_view name) const;

    const std::map<std::string, std::vector<double>, std::less<>>& all() const { return mValues; }
    bool operator==(const ParameterValues&) const = default;

  private:
    std::map<std::string, std::vector<double>, std::less<>> mValues;
};

nlohmann::json schemaToJson(const std::vector<ParameterSpec>& schema);

}  // namespace obscura
