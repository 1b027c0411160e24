#include "obscura/eval/EvalRunner.h"

#include <algorithm>
#include <chrono>

#include <OpenImageIO/imageio.h>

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

}  // namespace

Result<Frame> EvalRunner::renderReference(const EvalScene& es, const Scene& base) {
    Scene scene = base;
    scene.method = es.reference.method;
    scene.parameters = {};
    scene.settings.stepVoxels = es.reference.stepVoxels;
    if (Status s = applyParameters(mRenderer, scene, es.reference.parameters); !s) return s.error();
    // Progressive references accumulate while the scene stays the same.
    const int frames = mOptions.quick ? std::max(1, es.reference.frames / 4) : es.reference.frames;
    Result<Frame> frame = makeError("no reference frame");
    for (int i = 0; i < frames; ++i) {
        frame = mRenderer.render(scene);
        if (!frame) return frame;
    }
    return frame;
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

    const auto refStart = std::chrono::steady_clock::now();
    auto reference = renderReference(es, es.scene);
    if (!reference) return makeError(es.name + ": reference: " + reference.message());
    result.referenceMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - refStart)
            .count();
    result.referenceImage = "images/" + sceneTag + "_reference.png";
    writeRgba(mOptions.outDir / result.referenceImage, reference->width, reference->height,
              reference->rgba.data());
    log(es.name + ": reference " + es.reference.method + " in " +
        std::to_string(static_cast<int>(result.referenceMs)) + " ms");

    // Sweep references, rendered once for all methods.
    const int sweepFrames = es.sweep.kind == SweepKind::None
                                ? 0
                                : (mOptions.quick ? std::min(3, es.sweep.frames) : es.sweep.frames);
    std::vector<Frame> sweepReference;
    for (int i = 0; i < sweepFrames; ++i) {
        auto f = renderReference(
            es, sweepScene(es, i * (es.sweep.frames - 1) / std::max(1, sweepFrames - 1)));
        if (!f) return makeError(es.name + ": sweep reference: " + f.message());
        sweepReference.push_back(std::move(*f));
        result.sweepAngles.push_back(es.sweep.from + (es.sweep.to - es.sweep.from) * i /
                                                         std::max(1, sweepFrames - 1));
    }
    double referenceChange = 0.0;
    for (int i = 1; i < sweepFrames; ++i)
        referenceChange +=
            meanAbsoluteDifference(view(sweepReference[i - 1]), view(sweepReference[i]));

    const std::vector<std::string> methods =
        mOptions.methods.empty() ? es.methods : mOptions.methods;
    std::vector<QualitySetting> settings = es.settings;
    if (mOptions.quick && settings.size() > 1) settings = {settings.back()};
    for (const std::string& methodName : methods) {
        for (const QualitySetting& setting : settings) {
            EvalRow row;
            row.scene = es.name;
            row.method = methodName;
            row.setting = setting.name;
            Scene scene = es.scene;
            scene.method = methodName;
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
            const ImageErrors err = compareImages(view(last), view(*reference));
            row.rmse = err.rmse;
            row.psnr = err.psnr;
            row.ssim = err.ssim;
            // Failure flags: a frame that is one flat colour (while the
            // reference is not) is blank; an all-black one is black.
            const double uniform = uniformFraction(view(last));
            if (uniform > 0.999 && uniformFraction(view(*reference)) < 0.999)
                row.status = (last.rgba[0] + last.rgba[1] + last.rgba[2] == 0) ? "black" : "blank";

            const std::string tag =
                sceneTag + "_" + fileTag(methodName) + "_" + fileTag(setting.name);
            row.image = "images/" + tag + ".png";
            row.diffImage = "images/" + tag + "_diff.png";
            writeRgba(mOptions.outDir / row.image, last.width, last.height, last.rgba.data());
            const auto diff = differenceImage(view(last), view(*reference));
            writeRgba(mOptions.outDir / row.diffImage, last.width, last.height, diff.data());

            // Stability: error per sweep step and frame-to-frame change
            // relative to the reference's own change.
            std::vector<Frame> sweepFramesOut;
            for (int i = 0; i < sweepFrames; ++i) {
                Scene swept =
                    sweepScene(es, i * (es.sweep.frames - 1) / std::max(1, sweepFrames - 1));
                swept.method = scene.method;
                swept.parameters = scene.parameters;
                swept.settings.stepVoxels = scene.settings.stepVoxels;
                auto f = mRenderer.render(swept);
                if (!f) {
                    row.status = "error: sweep: " + f.message();
                    break;
                }
                row.sweepErrors.push_back(
                    compareImages(view(*f), view(sweepReference[static_cast<std::size_t>(i)]))
                        .rmse);
                sweepFramesOut.push_back(std::move(*f));
            }
            if (sweepFrames > 1 && sweepFramesOut.size() == static_cast<std::size_t>(sweepFrames)) {
                double change = 0.0;
                for (int i = 1; i < sweepFrames; ++i)
                    change += meanAbsoluteDifference(view(sweepFramesOut[i - 1]),
                                                     view(sweepFramesOut[i]));
                row.flicker = referenceChange > 0.0 ? change / referenceChange : change;
            }
            char line[256];
            std::snprintf(line, sizeof line,
                          "%s %s/%s: %.2f ms, RMSE %.4f, PSNR %.1f dB, SSIM %.3f, %s",
                          es.name.c_str(), methodName.c_str(), setting.name.c_str(), row.gpuMs,
                          row.rmse, row.psnr, row.ssim, row.status.c_str());
            log(line);
            result.rows.push_back(std::move(row));
        }
    }
    return result;
}

}  // namespace obscura
