#include "obscura/render/TransferFunction.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "obscura/util/EmbeddedFile.h"

namespace obscura {
namespace {

Result<TfPoint> parsePoint(const nlohmann::json& entry, std::size_t index) {
    const std::string where = "TransferFunction::fromJson(): point " + std::to_string(index);
    TfPoint point;
    std::vector<double> rgba;
    if (entry.is_array()) {
        if (entry.size() != 5) return makeError(where + ": expected [value, r, g, b, a]");
        for (const auto& v : entry)
            if (!v.is_number()) return makeError(where + ": non-numeric entry");
        point.value = entry[0].get<double>();
        for (int i = 1; i < 5; ++i)
            rgba.push_back(entry[static_cast<std::size_t>(i)].get<double>());
    } else if (entry.is_object()) {
        if (!entry.contains("value") || !entry["value"].is_number())
            return makeError(where + ": missing numeric \"value\"");
        if (!entry.contains("rgba") || !entry["rgba"].is_array() || entry["rgba"].size() != 4)
            return makeError(where + ": \"rgba\" must be an array of 4 numbers");
        point.value = entry["value"].get<double>();
        for (const auto& v : entry["rgba"]) {
            if (!v.is_number()) return makeError(where + ": non-numeric rgba");
            rgba.push_back(v.get<double>());
        }
    } else {
        return makeError(where + ": expected an object or an array");
    }
    if (!std::isfinite(point.value)) return makeError(where + ": value is not finite");
    for (double c : rgba)
        if (!std::isfinite(c) || c < 0.0 || c > 1.0)
            return makeError(where + ": colour and opacity must be in [0,1]");
    point.rgba = glm::vec4(rgba[0], rgba[1], rgba[2], rgba[3]);
    return point;
}

// FNV-1a over the bytes of the control points.
std::uint64_t fnv1a(const void* data, std::size_t size, std::uint64_t h) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
        h ^= bytes[i];
        h *= 1099511628211ull;
    }
    return h;
}

}  // namespace

double correctOpacity(double alpha, double stepRatio) {
    if (alpha >= 1.0) return 1.0;
    return 1.0 - std::pow(1.0 - alpha, stepRatio);
}

Result<TransferFunction> TransferFunction::fromPoints(std::vector<TfPoint> points,
                                                      std::string name) {
    if (points.empty()) return makeError("TransferFunction::fromPoints(): no control points");
    for (const TfPoint& p : points)
        if (!std::isfinite(p.value))
            return makeError("TransferFunction::fromPoints(): non-finite control point value");
    std::stable_sort(points.begin(), points.end(),
                     [](const TfPoint& a, const TfPoint& b) { return a.value < b.value; });
    TransferFunction tf;
    tf.mPoints = std::move(points);
    tf.mName = std::move(name);
    return tf;
}

Result<TransferFunction> TransferFunction::fromJson(const nlohmann::json& json,
                                                    ValueRange dataRange) {
    if (!json.is_object()) return makeError("TransferFunction::fromJson(): expected an object");
    if (!json.contains("points") || !json["points"].is_array())
        return makeError("TransferFunction::fromJson(): missing \"points\" array");
    if (json["points"].size() > 4096)
        return makeError("TransferFunction::fromJson(): more than 4096 control points");
    std::string domain = "normalized";
    if (json.contains("domain")) {
        if (!json["domain"].is_string())
            return makeError("TransferFunction::fromJson(): \"domain\" must be a string");
        domain = json["domain"].get<std::string>();
        if (domain != "normalized" && domain != "data")
            return makeError("TransferFunction::fromJson(): unknown domain '" + domain +
                             "' (normalized, data)");
    }
    std::vector<TfPoint> points;
    for (std::size_t i = 0; i < json["points"].size(); ++i) {
        auto point = parsePoint(json["points"][i], i);
        if (!point) return point.error();
        if (domain == "data") {
            const double span = dataRange.max - dataRange.min;
            point->value = span > 0.0 ? (point->value - dataRange.min) / span : 0.0;
        }
        points.push_back(*point);
    }
    std::string name = json.value("name", std::string());
    return fromPoints(std::move(points), std::move(name));
}

Result<TransferFunction> TransferFunction::fromJsonText(std::string_view text,
                                                        ValueRange dataRange) {
    nlohmann::json json = nlohmann::json::parse(text, nullptr, false);
    if (json.is_discarded()) return makeError("TransferFunction::fromJsonText(): invalid JSON");
    return fromJson(json, dataRange);
}

Result<TransferFunction> TransferFunction::load(std::string_view presetOrPath,
                                                ValueRange dataRange) {
    const std::string presetPath = std::string(presetOrPath) + ".json";
    if (const EmbeddedFile* preset = findEmbeddedFile(embeddedPresets(), presetPath)) {
        auto tf = fromJsonText(preset->contents, dataRange);
        if (!tf) return makeError("preset " + std::string(presetOrPath) + ": " + tf.message());
        return tf;
    }
    std::ifstream file{std::string(presetOrPath)};
    if (!file) {
        std::string names;
        for (const std::string& n : presetNames()) names += (names.empty() ? "" : ", ") + n;
        return makeError("TransferFunction::load(): '" + std::string(presetOrPath) +
                         "' is neither a preset (" + names + ") nor a readable JSON file");
    }
    std::stringstream text;
    text << file.rdbuf();
    auto tf = fromJsonText(text.str(), dataRange);
    if (!tf) return makeError(std::string(presetOrPath) + ": " + tf.message());
    return tf;
}

std::vector<std::string> TransferFunction::presetNames() {
    std::vector<std::string> names;
    for (const EmbeddedFile& f : embeddedPresets()) {
        std::string_view path = f.path;
        if (path.ends_with(".json")) names.emplace_back(path.substr(0, path.size() - 5));
    }
    return names;
}

nlohmann::json TransferFunction::toJson() const {
    nlohmann::json points = nlohmann::json::array();
    for (const TfPoint& p : mPoints)
        points.push_back({{"value", p.value}, {"rgba", {p.rgba.r, p.rgba.g, p.rgba.b, p.rgba.a}}});
    return {{"name", mName}, {"domain", "normalized"}, {"points", points}};
}

glm::vec4 TransferFunction::evaluate(double f) const {
    if (mPoints.empty()) return glm::vec4(0.0f);
    if (f <= mPoints.front().value) return mPoints.front().rgba;
    if (f >= mPoints.back().value) return mPoints.back().rgba;
    auto upper = std::upper_bound(mPoints.begin(), mPoints.end(), f,
                                  [](double v, const TfPoint& p) { return v < p.value; });
    const TfPoint& b = *upper;
    const TfPoint& a = *(upper - 1);
    const double span = b.value - a.value;
    const float t = span > 0.0 ? static_cast<float>((f - a.value) / span) : 1.0f;
    return glm::mix(a.rgba, b.rgba, t);
}

std::vector<glm::vec4> TransferFunction::bake(int size, double stepRatio) const {
    std::vector<glm::vec4> table(static_cast<std::size_t>(std::max(size, 2)));
    const double last = static_cast<double>(table.size() - 1);
    for (std::size_t i = 0; i < table.size(); ++i) {
        glm::vec4 v = evaluate(static_cast<double>(i) / last);
        v.a = static_cast<float>(correctOpacity(v.a, stepRatio));
        table[i] = v;
    }
    return table;
}

std::uint64_t TransferFunction::hash() const {
    std::uint64_t h = 1469598103934665603ull;
    for (const TfPoint& p : mPoints) {
        h = fnv1a(&p.value, sizeof p.value, h);
        const float c[4] = {p.rgba.r, p.rgba.g, p.rgba.b, p.rgba.a};
        h = fnv1a(c, sizeof c, h);
    }
    return h;
}

}  // namespace obscura
