#include "obscura/eval/EvalRunner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <OpenImageIO/imageio.h>

#include "obscura/eval/Banding.h"
#include "obscura/eval/DisplayImage.h"
#include "obscura/eval/Flip.h"
#include "obscura/eval/ImageMetrics.h"
#include "obscura/eval/TextUtil.h"

namespace obscura {
namespace {

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

ImageView view(const Frame& f) {
    return {f.width, f.height, f.rgba.data()};
}

bool writeRgba(const std::filesystem::path& path, int w, int h, const std::uint8_t* rgba) {
    auto out = OIIO::ImageOutput::create(path.string());
    if (!out) return false;
    OIIO::ImageSpec spec(w, h, 3, OIIO::TypeDesc::UINT8);
    if (!out->open(path.string(), spec)) return false;
    const bool ok = out->write_image(OIIO::TypeDesc::UINT8, rgba, 4);
    return out->close() && ok;
}

// Report images show what the metrics measure: the display-encoded frame.
bool writeDisplayImage(const std::filesystem::path& path, const RgbImage& image) {
    std::vector<std::uint8_t> rgba(image.pixels() * 4, 255);
    for (std::size_t i = 0; i < image.pixels(); ++i)
        for (std::size_t c = 0; c < 3; ++c)
            rgba[i * 4 + c] = static_cast<std::uint8_t>(
                std::lround(std::clamp(image.rgb[i * 3 + c], 0.0f, 1.0f) * 255.0f));
    return writeRgba(path, image.width, image.height, rgba.data());
}

Status applyParameters(const Renderer& renderer, Scene& scene, const nlohmann::json& params) {
    const RenderMethod* method = renderer.findMethod(scene.method);
    if (method == nullptr) return makeError("unknown method '" + scene.method + "'");
    if (!params.is_object())
        return makeError("parameters of " + scene.method + " must be an object");
    for (const auto& [name, value] : params.items())
        if (Status s = scene.parameters.setFromJson(method->parameters(), name, value); !s)
            return s;
    return {};
}

double stat(const Frame& f, const std::string& name, double fallback) {
    auto it = f.stats.find(name);
    return it == f.stats.end() ? fallback : it->second;
}

// A finished reference frame and what the metrics need from it.
struct ReferenceView {
    Frame frame;
    RgbImage display;
    std::vector<float> luma;
    std::vector<std::uint8_t> covered;
    ReferenceNoise noise;
};

// The scenes the errors are averaged over: the sweep's steps, or the scene.
std::vector<Scene> evaluatedViews(const EvalScene& es, bool quick, std::vector<double>& angles) {
    if (es.sweep.kind == SweepKind::None) return {es.scene};
    const int count = quick ? std::min(3, es.sweep.frames) : es.sweep.frames;
    std::vector<Scene> views;
    for (int i = 0; i < count; ++i) {
        const int step = i * (es.sweep.frames - 1) / std::max(1, count - 1);
        views.push_back(sweepScene(es, step));
        angles.push_back(es.sweep.from +
                         (es.sweep.to - es.sweep.from) * step / std::max(1, es.sweep.frames - 1));
    }
    return views;
}

// Renders the reference of one view until it is finished, or says why not.
Result<ReferenceView> renderReference(Renderer& renderer, const EvalScene& es, const Scene& base) {
    Scene scene = base;
    scene.method = es.reference.method;
    scene.parameters = {};
    scene.settings.stepVoxels = es.reference.stepVoxels;
    if (Status s = applyParameters(renderer, scene, es.reference.parameters); !s) return s.error();
    ReferenceView ref;
    int frames = 0;
    bool progressive = false, finished = false;
    while (frames < es.reference.maxFrames) {
        auto f = renderer.render(scene);
        if (!f) return f.error();
        ref.frame = std::move(*f);
        ++frames;
        progressive = ref.frame.stats.count("converged") > 0;
        finished = !progressive || stat(ref.frame, "converged", 0.0) >= 1.0;
        if (finished && frames >= es.reference.frames) break;
    }
    char why[256];
    if (!finished) {
        std::snprintf(why, sizeof why,
                      "reference unfinished: %.0f samples per pixel after %d frames (maxFrames "
                      "%d; %.0f bands per batch)",
                      stat(ref.frame, "samples", 0.0), frames, es.reference.maxFrames,
                      stat(ref.frame, "bands", 1.0));
        return makeError(why);
    }
    if (progressive && !ref.frame.standardError)
        return makeError(
            "reference reports no standard error (one batch: raise samples or lower "
            "samplesPerFrame)");
    ref.display = displayImage(view(ref.frame));
    ref.luma = displayLuma(ref.display);
    ref.covered = coveredPixels(view(ref.frame), glm::vec3(base.settings.background));
    ref.noise = referenceNoise(view(ref.frame),
                               progressive ? *ref.frame.standardError : std::vector<float>{});
    return ref;
}

// A method's scene for a view: the view's camera and light, the method's
// parameters and step.
Scene methodView(const Scene& view, const Scene& method) {
    Scene s = view;
    s.method = method.method;
    s.parameters = method.parameters;
    s.settings.stepVoxels = method.settings.stepVoxels;
    return s;
}

// Errors of one method frame per view, averaged; flicker from consecutive
// views. `frames[i]` belongs to `refs[i]`.
void measureRow(EvalRow& row, const std::vector<Frame>& frames,
                const std::vector<ReferenceView>& refs, double pixelsPerDegree) {
    double mse = 0, ssim = 0, flip = 0, banding = 0, bandRatio = 0, matched = 0, temporal = 0;
    RgbImage previous;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const RgbImage image = displayImage(view(frames[i]));
        const ImageErrors e = compareImages(image, refs[i].display);
        const double f = meanFlip(refs[i].display, image, pixelsPerDegree);
        const std::vector<float> luma = displayLuma(image);
        const BandingScore b = bandingScore(luma, refs[i].luma, refs[i].noise.differenceLumaSigma,
                                            refs[i].covered, image.width, image.height);
        bandRatio +=
            bandEnergyRatio(luma, refs[i].luma, refs[i].covered, image.width, image.height);
        matched += brightnessMatchedBandRatio(luma, refs[i].luma, refs[i].covered, image.width,
                                              image.height);
        mse += e.rmse * e.rmse;
        ssim += e.ssim;
        flip += f;
        banding += b.ratio;
        row.sweepErrors.push_back(e.rmse);
        row.sweepFlip.push_back(f);
        if (i > 0)
            temporal += temporalChangeMse(previous, image, refs[i - 1].display, refs[i].display);
        previous = image;
    }
    const double n = static_cast<double>(frames.size());
    row.rmse = std::sqrt(mse / n);
    row.psnr = psnrFromRmse(row.rmse);
    row.ssim = ssim / n;
    row.flip = flip / n;
    row.banding = banding / n;
    row.bandRatio = bandRatio / n;
    row.bandRatioMatched = matched / n;
    row.flicker = frames.size() > 1 ? std::sqrt(temporal / (n - 1.0)) : -1.0;
    row.measured = true;
}

// Appends " (ties A B)" to each ok row whose RMSE is within 2 reference
// standard errors of other ok rows' (differences the reference cannot
// resolve).
void markTies(std::vector<EvalRow>& rows, double referenceSe) {
    std::vector<std::string> ties(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i)
        for (std::size_t j = 0; j < rows.size(); ++j) {
            if (i == j || !rows[i].measured || !rows[j].measured) continue;
            if (!isOkStatus(rows[i].status) || !isOkStatus(rows[j].status)) continue;
            if (std::abs(rows[i].rmse - rows[j].rmse) <= 2.0 * referenceSe)
                ties[i] += " " + rows[j].method + "/" + rows[j].setting;
        }
    for (std::size_t i = 0; i < rows.size(); ++i)
        if (!ties[i].empty()) rows[i].status += " (ties" + ties[i] + ")";
}

}  // namespace

bool isOkStatus(const std::string& status) {
    return status == "ok" || status.starts_with("ok (");
}

Result<EvalSceneResult> EvalRunner::run(const EvalScene& es,
                                        const std::function<void(const std::string&)>& log) {
    EvalSceneResult result;
    result.scene = es.name;
    result.description = es.description;
    result.referenceMethod = es.reference.method;
    const std::filesystem::path imageDir = mOptions.outDir / "images";
    std::filesystem::create_directories(imageDir);
    const std::string sceneTag = fileTag(es.name);
    const std::vector<std::string> methods =
        mOptions.methods.empty() ? es.methods : mOptions.methods;
    std::vector<QualitySetting> settings = es.settings;
    if (mOptions.quick && settings.size() > 1) settings = {settings.back()};

    // References of every evaluated view, each finished, rendered once for
    // all methods.
    const std::vector<Scene> views = evaluatedViews(es, mOptions.quick, result.sweepAngles);
    const auto refStart = std::chrono::steady_clock::now();
    std::vector<ReferenceView> refs;
    double seSquares = 0.0;
    for (const Scene& v : views) {
        auto ref = renderReference(mRenderer, es, v);
        if (!ref) {
            result.status = ref.message();
            log(es.name + ": " + result.status + "; no error figures");
            for (const std::string& m : methods)
                for (const QualitySetting& s : settings) {
                    EvalRow row;
                    row.scene = es.name;
                    row.method = m;
                    row.setting = s.name;
                    row.status = result.status;
                    result.rows.push_back(row);
                }
            return result;
        }
        seSquares += ref->noise.standardError * ref->noise.standardError;
        refs.push_back(std::move(*ref));
    }
    result.referenceSe = std::sqrt(seSquares / static_cast<double>(refs.size()));
    result.referenceMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - refStart)
            .count();
    result.referenceImage = "images/" + sceneTag + "_reference.png";
    writeDisplayImage(mOptions.outDir / result.referenceImage, refs[0].display);
    char line[512];
    std::snprintf(line, sizeof line,
                  "%s: reference %s, %zu view(s), finished in %.0f ms, standard error %.5f",
                  es.name.c_str(), es.reference.method.c_str(), refs.size(), result.referenceMs,
                  result.referenceSe);
    log(line);

    for (const std::string& methodName : methods) {
        for (const QualitySetting& setting : settings) {
            EvalRow row;
            row.scene = es.name;
            row.method = methodName;
            row.setting = setting.name;
            row.referenceSe = result.referenceSe;
            Scene scene = es.scene;
            scene.method = methodOfKey(methodName);
            scene.settings.stepVoxels = setting.stepVoxels;
            auto params = es.methodParameters.find(methodName);
            if (params != es.methodParameters.end())
                if (Status s = applyParameters(mRenderer, scene, params->second); !s) {
                    row.status = "error: " + s.message();
                    result.rows.push_back(row);
                    continue;
                }
            // Cold start: drop every cached structure so the first frame
            // pays the method's preprocessing.
            mRenderer.cache().clear();
            auto first = mRenderer.render(scene);
            if (!first) {
                row.status = "error: " + first.message();
                result.rows.push_back(row);
                log(es.name + " " + methodName + "/" + setting.name + ": " + row.status);
                continue;
            }
            std::vector<double> gpu, wall;
            Frame last;
            const int runs = mOptions.quick ? 2 : mOptions.runs;
            for (int i = 0; i < mOptions.warmup + runs; ++i) {
                auto f = mRenderer.render(scene);
                if (!f) {
                    row.status = "error: " + f.message();
                    break;
                }
                if (i >= mOptions.warmup) {
                    gpu.push_back(f->gpuMs);
                    wall.push_back(f->wallMs);
                }
                last = std::move(*f);
            }
            if (row.status != "ok") {
                result.rows.push_back(row);
                continue;
            }
            row.gpuMs = median(gpu);
            row.wallMs = median(wall);
            row.preprocessMs = std::max(0.0, first->wallMs - row.wallMs);
            row.memoryBytes = last.structureBytes;

            // One frame per evaluated view (the timed frame when the scene
            // has no sweep).
            std::vector<Frame> frames;
            if (es.sweep.kind == SweepKind::None) frames.push_back(std::move(last));
            for (std::size_t i = frames.size(); i < views.size(); ++i) {
                auto f = mRenderer.render(methodView(views[i], scene));
                if (!f) {
                    row.status = "error: sweep: " + f.message();
                    break;
                }
                frames.push_back(std::move(*f));
            }
            if (row.status != "ok") {
                result.rows.push_back(row);
                continue;
            }
            measureRow(row, frames, refs, mOptions.pixelsPerDegree);
            // Failure flags: a frame that is one flat colour (while the
            // reference is not) is blank; an all-black one is black.
            const Frame& shown = frames[0];
            if (uniformFraction(view(shown)) > 0.999 &&
                uniformFraction(view(refs[0].frame)) < 0.999)
                row.status =
                    (shown.rgba[0] + shown.rgba[1] + shown.rgba[2] == 0) ? "black" : "blank";

            const std::string tag =
                sceneTag + "_" + fileTag(methodName) + "_" + fileTag(setting.name);
            row.image = "images/" + tag + ".png";
            row.diffImage = "images/" + tag + "_diff.png";
            const RgbImage shownDisplay = displayImage(view(shown));
            writeDisplayImage(mOptions.outDir / row.image, shownDisplay);
            const auto diff = differenceImage(shownDisplay, refs[0].display);
            writeRgba(mOptions.outDir / row.diffImage, shown.width, shown.height, diff.data());
            std::snprintf(line, sizeof line,
                          "%s %s/%s: %.2f ms, RMSE %.4f, FLIP %.4f, banding %.2f, band ratio %.3f "
                          "(brightness-matched %.3f), flicker %.4f, SSIM %.3f, %s",
                          es.name.c_str(), methodName.c_str(), setting.name.c_str(), row.gpuMs,
                          row.rmse, row.flip, row.banding, row.bandRatio, row.bandRatioMatched,
                          row.flicker, row.ssim, row.status.c_str());
            log(line);
            result.rows.push_back(std::move(row));
        }
    }
    markTies(result.rows, result.referenceSe);
    return result;
}

}  // namespace obscura
