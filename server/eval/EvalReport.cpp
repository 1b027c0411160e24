#include "obscura/eval/EvalReport.h"

#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

#include "obscura/eval/SvgChart.h"
#include "obscura/eval/TextUtil.h"

namespace obscura {
namespace {

std::string csvField(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string out = "\"";
    for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
}

Status writeText(const std::filesystem::path& path, const std::string& text) {
    std::ofstream out(path);
    out << text;
    if (!out) return makeError("writeEvalReport(): cannot write " + path.string());
    return {};
}

}  // namespace

Status writeEvalReport(const std::filesystem::path& outDir,
                       const std::vector<EvalSceneResult>& results) {
    std::filesystem::create_directories(outDir / "charts");
    std::string csv = std::string(EVAL_CSV_HEADER) + "\n";
    nlohmann::json json = nlohmann::json::array();
    std::string body;
    char buf[1024];
    for (const EvalSceneResult& r : results) {
        std::vector<ChartPoint> points;
        std::vector<ChartSeries> stability;
        for (const EvalRow& row : r.rows) {
            std::snprintf(buf, sizeof buf, "%.3f,%.3f,%.6f,%.3f,%.5f,%.5f,%zu,%.3f,", row.gpuMs,
                          row.wallMs, row.rmse, row.psnr, row.ssim, row.flicker, row.memoryBytes,
                          row.preprocessMs);
            csv += csvField(row.scene) + "," + csvField(row.method) + "," + csvField(row.setting) +
                   "," + buf + csvField(row.status) + "\n";
            json.push_back({{"scene", row.scene},
                            {"method", row.method},
                            {"setting", row.setting},
                            {"gpu_ms", row.gpuMs},
                            {"wall_ms", row.wallMs},
                            {"rmse", row.rmse},
                            {"psnr", row.psnr},
                            {"ssim", row.ssim},
                            {"flicker", row.flicker},
                            {"memory_bytes", row.memoryBytes},
                            {"preprocess_ms", row.preprocessMs},
                            {"status", row.status},
                            {"image", row.image},
                            {"diff_image", row.diffImage},
                            {"sweep_rmse", row.sweepErrors},
                            {"reference", r.referenceMethod}});
            if (row.status == "ok")
                points.push_back({row.gpuMs, row.rmse, row.method + "/" + row.setting});
            if (!row.sweepErrors.empty()) {
                ChartSeries series{row.method + "/" + row.setting, {}};
                for (std::size_t i = 0; i < row.sweepErrors.size() && i < r.sweepAngles.size(); ++i)
                    series.points.push_back({r.sweepAngles[i], row.sweepErrors[i], ""});
                stability.push_back(series);
            }
        }
        const std::string tag = fileTag(r.scene);
        const std::string pareto = "charts/" + tag + "_error_vs_time.svg";
        if (Status s = writeText(outDir / pareto,
                                 scatterChartSvg(r.scene + ": error vs frame time (reference " +
                                                     r.referenceMethod + ")",
                                                 "GPU frame time (ms)", "RMSE", points, true));
            !s)
            return s;
        body +=
            "<h2>" + escapeMarkup(r.scene) + "</h2>\n<p>" + escapeMarkup(r.description) + "</p>\n";
        body += "<p>Reference: <code>" + escapeMarkup(r.referenceMethod) + "</code> (" +
                std::to_string(static_cast<int>(r.referenceMs)) + " ms)</p>\n";
        body += "<img src=\"" + pareto + "\" alt=\"error vs time\">\n";
        if (!stability.empty()) {
            const std::string chart = "charts/" + tag + "_stability.svg";
            if (Status s = writeText(outDir / chart,
                                     lineChartSvg(r.scene + ": error during the sweep",
                                                  "sweep angle (degrees)", "RMSE", stability));
                !s)
                return s;
            body += "<img src=\"" + chart + "\" alt=\"stability\">\n";
        }
        body +=
            "<table><tr><th>method/setting</th><th>image</th><th>|diff| x4</th><th>GPU ms</th>"
            "<th>RMSE</th><th>PSNR</th><th>SSIM</th><th>flicker</th><th>memory</th>"
            "<th>preprocess ms</th><th>status</th></tr>\n";
        body += "<tr><td>reference</td><td><img class=\"t\" src=\"" + r.referenceImage +
                "\"></td><td></td><td colspan=\"8\"></td></tr>\n";
        for (const EvalRow& row : r.rows) {
            std::snprintf(buf, sizeof buf,
                          "<td>%.2f</td><td>%.4f</td><td>%.1f</td><td>%.3f</td><td>%s</td><td>%.1f "
                          "MiB</td><td>%.1f</td>",
                          row.gpuMs, row.rmse, row.psnr, row.ssim,
                          row.flicker < 0 ? "-" : std::to_string(row.flicker).substr(0, 5).c_str(),
                          static_cast<double>(row.memoryBytes) / 1048576.0, row.preprocessMs);
            body += "<tr><td>" + escapeMarkup(row.method + "/" + row.setting) +
                    "</td><td><img class=\"t\" src=\"" + row.image +
                    "\"></td><td><img class=\"t\" src=\"" + row.diffImage + "\"></td>" + buf +
                    "<td>" + escapeMarkup(row.status) + "</td></tr>\n";
        }
        body += "</table>\n";
    }
    if (Status s = writeText(outDir / "results.csv", csv); !s) return s;
    if (Status s = writeText(outDir / "results.json", json.dump(2) + "\n"); !s) return s;
    const std::string page =
        "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>Obscura evaluation</title>"
        "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
        "td,th{border:1px solid #ccc;padding:4px 8px;text-align:right}img.t{width:128px;"
        "image-rendering:pixelated}</style></head><body>\n<h1>Obscura: speed versus accuracy</h1>\n"
        "<p>Errors are against each scene's reference, on display-referred 8-bit RGB. Flicker is "
        "the method's mean frame-to-frame change during the sweep divided by the "
        "reference's.</p>\n" +
        body + "</body></html>\n";
    return writeText(outDir / "report.html", page);
}

}  // namespace obscura
