#include "obscura/session/MethodBands.h"

#include <algorithm>
#include <cmath>

namespace obscura {
namespace {

const ParameterSpec* findSpec(const std::vector<ParameterSpec>& schema, std::string_view name) {
    for (const ParameterSpec& spec : schema)
        if (spec.name == name) return &spec;
    return nullptr;
}

// The session's value of a parameter, else its default; nothing when the
// method has no such parameter.
std::optional<double> valueOf(const std::vector<ParameterSpec>& schema,
                              const ParameterValues& values, std::string_view name) {
    const ParameterSpec* spec = findSpec(schema, name);
    if (spec == nullptr || spec->defaultValue.empty()) return std::nullopt;
    const auto own = values.all().find(name);
    return own != values.all().end() && !own->second.empty() ? own->second.front()
                                                             : spec->defaultValue.front();
}

double statOr(const std::map<std::string, double>& stats, const char* name, double fallback) {
    const auto it = stats.find(name);
    return it == stats.end() || !std::isfinite(it->second) ? fallback : it->second;
}

}  // namespace

std::optional<double> bandStepsForBudget(const SliceCost& cost, double ceiling, double minimum,
                                         std::chrono::nanoseconds budget) {
    const auto ns = cost.nsPerPixelSample();
    if (!ns || !(*ns > 0.0) || budget.count() <= 0) return std::nullopt;
    const double steps = std::floor(static_cast<double>(budget.count()) / *ns);
    if (!std::isfinite(steps)) return std::nullopt;
    return std::clamp(steps, minimum, std::max(minimum, ceiling));
}

void fitBandsToBudget(const std::vector<ParameterSpec>& schema, ParameterValues& values,
                      const SliceCost& cost, std::chrono::nanoseconds budget) {
    const auto ceiling = valueOf(schema, values, BAND_STEPS_PARAMETER);
    if (!ceiling) return;
    const auto steps =
        bandStepsForBudget(cost, *ceiling, findSpec(schema, BAND_STEPS_PARAMETER)->min, budget);
    if (steps) (void)values.set(schema, BAND_STEPS_PARAMETER, {*steps});  // in range by clamp
}

double bandSteps(const std::map<std::string, double>& stats) {
    return std::max(statOr(stats, "bandSteps", 0.0), 0.0);
}

std::chrono::nanoseconds inputCostOf(const std::map<std::string, double>& stats,
                                     std::chrono::nanoseconds took) {
    const double bands = std::clamp(statOr(stats, "bands", 1.0), 1.0, 65536.0);
    return std::chrono::nanoseconds(
        static_cast<std::int64_t>(static_cast<double>(took.count()) * bands));
}

}  // namespace obscura
