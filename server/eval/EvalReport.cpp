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

std::string number(double v, const char* format, bool measured) {
    if (!measured) return "";
    char buf[64];
    std::snprintf(buf, sizeof buf, format, v);
    return buf;
}

std::string csvRow(const EvalRow& row) {
    const bool m = row.measured;
    std::string line =
        csvField(row.scene) + "," + csvField(row.method) + "," + csvField(row.setting) + ",";
    for (const std::string& field :
         {number(row.gpuMs, "%.3f", m), number(row.wallMs, "%.3f", m), number(row.rmse, "%.6f", m),
          number(row.psnr, "%.3f", m), number(row.ssim, "%.5f", m), number(row.flip, "%.5f", m),
          number(row.banding, "%.4f", m), number(row.flicker, "%.6f", m),
          number(row.referenceSe, "%.6f", m), m ? std::to_string(row.memoryBytes) : std::string(),
          number(row.preprocessMs, "%.3f", m)})
        line += field + ",";
    return line + csvField(row.status);
}

nlohmann::json jsonRow(const EvalRow& row, const std::string& referenceMethod) {
    nlohmann::json j = {{"scene", row.scene},
                        {"method", row.method},
                        {"setting", row.setting},
                        {"status", row.status},
                        {"reference", referenceMethod}};
    if (!row.measured) return j;
    j.update({{"gpu_ms", row.gpuMs},
              {"wall_ms", row.wallMs},
              {"rmse", row.rmse},
              {"psnr", row.psnr},
              {"ssim", row.ssim},
              {"flip", row.flip},
              {"banding", row.banding},
              {"band_ratio", row.bandRatio},
              {"band_ratio_matched", row.bandRatioMatched},
              {"flicker", row.flicker},
              {"reference_se", row.referenceSe},
              {"memory_bytes", row.memoryBytes},
              {"preprocess_ms", row.preprocessMs},
              {"image", row.image},
              {"diff_image", row.diffImage},
              {"sweep_rmse", row.sweepErrors},
              {"sweep_flip", row.sweepFlip}});
    return j;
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
            csv += csvRow(row) + "\n";
            json.push_back(jsonRow(row, r.referenceMethod));
            if (row.measured && isOkStatus(row.status))
                points.push_back({row.gpuMs, row.flip, row.method + "/" + row.setting});
            if (row.sweepFlip.size() > 1) {
                ChartSeries series{row.method + "/" + row.setting, {}};
                for (std::size_t i = 0; i < row.sweepFlip.size() && i < r.sweepAngles.size(); ++i)
                    series.points.push_back({r.sweepAngles[i], row.sweepFlip[i], ""});
                stability.push_back(series);
            }
        }
        const std::string tag = fileTag(r.scene);
        const std::string pareto = "charts/" + tag + "_error_vs_time.svg";
        if (Status s = writeText(outDir / pareto,
                                 scatterChartSvg(r.scene + ": error vs frame time (reference " +
                                                     r.referenceMethod + ")",
                                                 "GPU frame time (ms)", "mean FLIP", points, true));
            !s)
            return s;
        body +=
            "<h2>" + escapeMarkup(r.scene) + "</h2>\n<p>" + escapeMarkup(r.description) + "</p>\n";
        std::snprintf(buf, sizeof buf, " (%d ms, standard error %.5f)",
                      static_cast<int>(r.referenceMs), r.referenceSe);
        body +=
            "<p>Reference: <code>" + escapeMarkup(r.referenceMethod) + "</code>" + buf + "</p>\n";
        if (r.status != "ok")
            body +=
                "<p><b>Scene failed: " + escapeMarkup(r.status) + ". No error figures.</b></p>\n";
        body += "<img src=\"" + pareto + "\" alt=\"error vs time\">\n";
        if (!stability.empty()) {
            const std::string chart = "charts/" + tag + "_stability.svg";
            if (Status s = writeText(outDir / chart,
                                     lineChartSvg(r.scene + ": error during the sweep",
                                                  "sweep angle (degrees)", "FLIP", stability));
                !s)
                return s;
            body += "<img src=\"" + chart + "\" alt=\"stability\">\n";
        }
        body +=
            "<table><tr><th>method/setting</th><th>image</th><th>|diff| x4</th><th>GPU ms</th>"
            "<th>FLIP</th><th>banding</th><th>RMSE</th><th>PSNR</th><th>SSIM</th><th>flicker</th>"
            "<th>memory</th><th>preprocess ms</th><th>status</th></tr>\n";
        body += "<tr><td>reference</td><td><img class=\"t\" src=\"" + r.referenceImage +
                "\"></td><td></td><td colspan=\"10\"></td></tr>\n";
        for (const EvalRow& row : r.rows) {
            if (row.measured)
                std::snprintf(
                    buf, sizeof buf,
                    "<td>%.2f</td><td>%.4f</td><td>%.2f</td><td>%.4f</td><td>%.1f</td><td>%.3f</td>"
                    "<td>%s</td><td>%.1f MiB</td><td>%.1f</td>",
                    row.gpuMs, row.flip, row.banding, row.rmse, row.psnr, row.ssim,
                    row.flicker < 0 ? "-" : std::to_string(row.flicker).substr(0, 6).c_str(),
                    static_cast<double>(row.memoryBytes) / 1048576.0, row.preprocessMs);
            else
                std::snprintf(buf, sizeof buf, "<td colspan=\"9\">-</td>");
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
        "<p>Errors are against each scene's finished reference, on the display-encoded image "
        "(sRGB transfer applied to the 8-bit linear frames), averaged over the sweep's frames. "
        "FLIP: LDR-FLIP at 67 pixels per degree (Andersson et al. 2020). Banding: band-pass "
        "(structures 2-16 px) energy of the luma difference over covered pixels, relative to the "
        "reference's noise (1: indistinguishable). Flicker: RMS of (method's frame-to-frame change "
        "- reference's). A status 'ties' lists rows whose RMSE is within 2 reference standard "
        "errors. Definitions: docs/methods/evaluation.md.</p>\n" +
        body + "</body></html>\n";
    return writeText(outDir / "report.html", page);
}

}  // namespace obscura
