#include "render/reference/BleedEnvironment.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <thread>

#include "render/lhist/ClusteredHistograms.h"
#include "render/lhist/LhistTable.h"
#include "render/lhist/LocalHistograms.h"

namespace obscura {
namespace {

// Runs fn(z) for every slice z on `threads` workers (slices interleaved, so
// every worker gets a share of the busy middle of the volume).
template <typename Fn>
void forEachSlice(int slices, int threads, Fn fn) {
    if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    threads = std::clamp(threads, 1, std::max(slices, 1));
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
        pool.emplace_back([&, t] {
            for (int z = t; z < slices; z += threads) fn(z);
        });
    for (std::thread& worker : pool) worker.join();
}

// The volume as the histograms see it: voxels are cubes of their value
// (nearest), outside the volume nothing, and the voxel whose environment
// is gathered is no part of it (the histograms leave the centre out). The
// TF of every voxel is looked up once, its opacity corrected to the step.
class VoxelTfSampler {
  public:
    VoxelTfSampler(const BinnedVolume& binned, std::span<const glm::vec4> tf, float step)
        : mDims(binned.dims()),
          mTf(static_cast<std::size_t>(mDims.x) * static_cast<std::size_t>(mDims.y) *
              static_cast<std::size_t>(mDims.z)) {
        std::size_t i = 0;
        for (int z = 0; z < mDims.z; ++z)
            for (int y = 0; y < mDims.y; ++y)
                for (int x = 0; x < mDims.x; ++x, ++i) {
                    const glm::vec4 c = transfer(tf, binned.valueAt(x, y, z));
                    const float a = 1.0f - std::pow(std::max(1.0f - c.a, 0.0f), step);
                    mTf[i] = glm::vec4(glm::vec3(c), a);
                }
    }

    // Straight colour and step opacity of the voxel holding p (continuous
    // voxel coordinates, centres at integers); zero in `centre`.
    glm::vec4 at(glm::vec3 p, glm::ivec3 centre) const {
        const glm::ivec3 v(glm::floor(p + 0.5f));
        if (v == centre || glm::any(glm::lessThan(v, glm::ivec3(0))) ||
            glm::any(glm::greaterThanEqual(v, mDims)))
            return glm::vec4(0.0f);
        return mTf[(static_cast<std::size_t>(v.z) * mDims.y + v.y) * mDims.x + v.x];
    }

  private:
    // The table read as the GPU reads a linear 1D texture at tableCoord(f).
    static glm::vec4 transfer(std::span<const glm::vec4> tf, float f) {
        const float u = std::clamp(f, 0.0f, 1.0f) * static_cast<float>(tf.size() - 1);
        const auto i = std::min(static_cast<std::size_t>(u), tf.size() - 2);
        return glm::mix(tf[i], tf[i + 1], u - static_cast<float>(i));
    }

    glm::ivec3 mDims;
    std::vector<glm::vec4> mTf;
};

}  // namespace

struct BleedGatherer::Impl {
    Impl(const Volume& volume, std::span<const glm::vec4> tf, const BleedEnvironmentParameters& p)
        : parameters(p), binned(volume, p.bins) {
        const float radius = static_cast<float>(p.radius);
        steps = std::max(1, static_cast<int>(std::ceil(radius / p.stepVoxels)));
        step = radius / static_cast<float>(steps);
        if (p.weighting == BleedWeighting::Histogram) {
            // lhist's table of an identity codebook (cluster j = all mass in
            // bin j) is its per-bin weight (tau_a tau_rgb, tau_a)(j) / M(r):
            // the exact summands of its Eq. 4 and 5, TF binning and
            // normalisation included.
            ClusteredHistograms identity;
            identity.dims = {1, 1, 1};
            identity.bins = p.bins;
            identity.clusters = p.bins;
            identity.radius = p.radius;
            identity.codebook.assign(static_cast<std::size_t>(p.bins) * p.bins, 0.0f);
            for (int j = 0; j < p.bins; ++j)
                identity.codebook[static_cast<std::size_t>(j) * p.bins + j] = 1.0f;
            perBin = computeEnvironmentTable(identity, tf,
                                             fullHemisphereMass(p.radius, volume.spacing), {});
            kernel.emplace(binned, p.radius, volume.spacing);
        } else {
            sampler.emplace(binned, tf, step);
            const double minSpacing =
                std::min({volume.spacing.x, volume.spacing.y, volume.spacing.z});
            perVoxel = glm::vec3(minSpacing / volume.spacing);  // d_min -> voxels
            for (const glm::vec3& w : fibonacciSphere(p.directions))
                rays.push_back({w, w * perVoxel * step});
        }
    }

    struct Ray {
        glm::vec3 direction;  // unit, in d_min space
        glm::vec3 step;       // one quadrature step in voxels
    };

    BleedEntries histogramEntries(int x, int y, int z) const {
        // Scratch histograms per thread (compute() clears them).
        thread_local int scratchBins = -1;
        thread_local SparseHistogram forward(1), backward(1);
        if (scratchBins != parameters.bins) {
            forward = SparseHistogram(parameters.bins);
            backward = SparseHistogram(parameters.bins);
            scratchBins = parameters.bins;
        }
        kernel->compute(x, y, z, forward, backward);
        auto sum = [&](const SparseHistogram& histogram) {
            glm::vec4 total(0.0f);
            for (std::uint16_t b : histogram.touched()) total += histogram.weight(b) * perBin[b];
            return total;
        };
        return {sum(forward), sum(backward)};
    }

    BleedEntries transmittanceEntries(int x, int y, int z) const {
        // The split of LocalHistogramKernel::compute: flat f splits along z,
        // directions within the tolerance of the plane count half in each.
        const glm::vec3 gradient = binned.gradientAt(x, y, z);
        const float magnitude = glm::length(gradient);
        const glm::vec3 g = magnitude * magnitude < 1e-12f ? glm::vec3(0.0f, 0.0f, 1.0f) : gradient;
        const float tolerance = 1e-5f * glm::length(g);
        const glm::ivec3 centre(x, y, z);
        const glm::vec3 origin(centre);
        // The open side's rays start openOffset voxels out along the outward
        // normal at surfaces (faded in with the gradient as lhist's offset).
        const float surface = glm::smoothstep(parameters.fadeLow, parameters.fadeHigh, magnitude);
        const glm::vec3 openOrigin =
            magnitude > 0.0f
                ? origin - surface * parameters.openOffset * (gradient / magnitude) * perVoxel
                : origin;
        glm::vec4 forward(0.0f), backward(0.0f);
        float forwardWeight = 0.0f, backwardWeight = 0.0f;
        for (const Ray& ray : rays) {
            const float side = glm::dot(ray.direction, g);
            const glm::vec3 start = side < -tolerance ? openOrigin : origin;
            glm::vec4 seen(0.0f);  // (sum T a c, sum T a)
            float transmittance = 1.0f;
            for (int i = 0; i < steps && transmittance > 1e-4f; ++i) {
                const glm::vec4 c =
                    sampler->at(start + (static_cast<float>(i) + 0.5f) * ray.step, centre);
                if (c.a <= 0.0f) continue;
                seen += transmittance * c.a * glm::vec4(glm::vec3(c), 1.0f);
                transmittance *= 1.0f - c.a;
            }
            const float forwardShare = side > tolerance ? 1.0f : side < -tolerance ? 0.0f : 0.5f;
            forward += forwardShare * seen;
            backward += (1.0f - forwardShare) * seen;
            forwardWeight += forwardShare;
            backwardWeight += 1.0f - forwardShare;
        }
        return {forwardWeight > 0.0f ? forward / forwardWeight : forward,
                backwardWeight > 0.0f ? backward / backwardWeight : backward};
    }

    BleedEnvironmentParameters parameters;
    BinnedVolume binned;
    int steps = 1;
    float step = 1.0f;
    std::vector<glm::vec4> perBin;
    std::optional<LocalHistogramKernel> kernel;
    std::optional<VoxelTfSampler> sampler;
    std::vector<Ray> rays;
    glm::vec3 perVoxel{1.0f};
};

static Status validateBleedParameters(const Volume& volume, std::span<const glm::vec4> voxelStepTf,
                                      const BleedEnvironmentParameters& parameters) {
    if (parameters.radius < 1 || parameters.radius > 32)
        return makeError("reference-bleed: radius must be 1..32 voxels");
    if (parameters.directions < 2)
        return makeError("reference-bleed: at least 2 directions are needed");
    if (!(parameters.stepVoxels > 0.0f))
        return makeError("reference-bleed: the ray step must be positive");
    if (!(parameters.openOffset >= 0.0f && parameters.openOffset <= 4.0f))
        return makeError("reference-bleed: openOffset must be 0..4 voxels");
    if (parameters.bins < 2 || parameters.bins > 4096)
        return makeError("reference-bleed: bins must be 2..4096");
    if (voxelStepTf.size() < 2) return makeError("reference-bleed: empty transfer function table");
    if (glm::any(glm::lessThan(volume.dims, glm::ivec3(1))))
        return makeError("reference-bleed: empty volume");
    return {};
}

Result<std::unique_ptr<BleedGatherer>> BleedGatherer::create(
    const Volume& volume, std::span<const glm::vec4> voxelStepTf,
    const BleedEnvironmentParameters& parameters) {
    if (Status s = validateBleedParameters(volume, voxelStepTf, parameters); !s) return s.error();
    auto gatherer = std::unique_ptr<BleedGatherer>(new BleedGatherer());
    gatherer->mImpl = std::make_unique<Impl>(volume, voxelStepTf, parameters);
    return gatherer;
}

BleedGatherer::~BleedGatherer() = default;

BleedEntries BleedGatherer::entries(int x, int y, int z) const {
    return mImpl->parameters.weighting == BleedWeighting::Histogram
               ? mImpl->histogramEntries(x, y, z)
               : mImpl->transmittanceEntries(x, y, z);
}

namespace {

GlTexture environmentTexture(glm::ivec3 dims, const std::vector<glm::vec4>& values) {
    GlTexture texture = createTexture(GL_TEXTURE_3D);
    const GLuint id = texture.id();
    glTextureStorage3D(id, 1, GL_RGBA32F, dims.x, dims.y, dims.z);
    glTextureSubImage3D(id, 0, 0, 0, 0, dims.x, dims.y, dims.z, GL_RGBA, GL_FLOAT, values.data());
    glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return texture;
}

}  // namespace

std::vector<glm::vec3> fibonacciSphere(int count) {
    std::vector<glm::vec3> directions;
    const double goldenAngle = M_PI * (3.0 - std::sqrt(5.0));
    for (int k = 0; k < count; ++k) {
        const double z = 1.0 - (2.0 * k + 1.0) / count;
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
        const double phi = goldenAngle * k;
        directions.emplace_back(static_cast<float>(r * std::cos(phi)),
                                static_cast<float>(r * std::sin(phi)), static_cast<float>(z));
    }
    return directions;
}

double bleedGatherWork(const Volume& volume, const BleedEnvironmentParameters& parameters) {
    const double voxels = static_cast<double>(volume.voxelCount());
    const double r = std::max(parameters.radius, 0);
    if (parameters.weighting == BleedWeighting::Histogram) return voxels * 4.19 * r * r * r;
    return voxels * std::max(parameters.directions, 0) *
           std::ceil(r / std::max(parameters.stepVoxels, 1e-3f));
}

Result<BleedEnvironment> computeBleedEnvironment(const Volume& volume,
                                                 std::span<const glm::vec4> voxelStepTf,
                                                 const BleedEnvironmentParameters& parameters) {
    auto gatherer = BleedGatherer::create(volume, voxelStepTf, parameters);
    if (!gatherer) return gatherer.error();
    const double work = bleedGatherWork(volume, parameters);
    if (work > MAX_BLEED_GATHER_WORK) {
        char message[256];
        std::snprintf(message, sizeof message,
                      "reference-bleed: gathering would take %.3g lookups (limit %.3g): lower "
                      "directions or radius, raise rayStep, or use a smaller volume",
                      work, MAX_BLEED_GATHER_WORK);
        return makeError(message);
    }
    const glm::ivec3 dims = volume.dims;
    BleedEnvironment result;
    result.dims = dims;
    result.forward.assign(volume.voxelCount(), glm::vec4(0.0f));
    result.backward.assign(volume.voxelCount(), glm::vec4(0.0f));
    forEachSlice(dims.z, parameters.threads, [&](int z) {
        std::size_t i = static_cast<std::size_t>(z) * dims.y * dims.x;
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x, ++i) {
                const BleedEntries e = (*gatherer)->entries(x, y, z);
                result.forward[i] = e.forward;
                result.backward[i] = e.backward;
            }
    });
    return result;
}

std::shared_ptr<BleedEnvironmentTexture> BleedEnvironmentTexture::build(
    const BleedEnvironment& environment, double computeMs) {
    auto result = std::make_shared<BleedEnvironmentTexture>();
    result->mDims = environment.dims;
    result->mComputeMs = computeMs;
    result->mForward = environmentTexture(environment.dims, environment.forward);
    result->mBackward = environmentTexture(environment.dims, environment.backward);
    return result;
}

}  // namespace obscura
