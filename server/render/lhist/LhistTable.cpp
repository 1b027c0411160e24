#include "render/lhist/LhistTable.h"

#include <algorithm>
#include <chrono>

#include "render/lhist/LocalHistograms.h"

namespace obscura {

double fullHemisphereMass(int radius, glm::dvec3 spacing) {
    // Each hemisphere holds half of the sphere's offsets' weight (plane
    // voxels count half in each, the sphere is point symmetric) and is
    // divided by half the offset count: the mean weight over the sphere.
    const std::vector<SphereOffset> offsets = sphereOffsets(radius, spacing);
    if (offsets.empty()) return 1.0;
    double sum = 0.0;
    for (const SphereOffset& o : offsets) sum += o.weight;
    return sum / static_cast<double>(offsets.size());
}

namespace {

// Per bin: the mean of (tau_a tau_rgb, tau_a) over the TF entries inside the
// bin (entry i sits at f = i / (size - 1), as the ray caster reads it).
std::vector<glm::vec4> binnedTf(std::span<const glm::vec4> tf, int bins) {
    std::vector<glm::dvec4> sum(static_cast<std::size_t>(bins), glm::dvec4(0.0));
    std::vector<int> count(static_cast<std::size_t>(bins), 0);
    const double last = static_cast<double>(tf.size() > 1 ? tf.size() - 1 : 1);
    for (std::size_t i = 0; i < tf.size(); ++i) {
        const double f = static_cast<double>(i) / last;
        const auto bin = static_cast<std::size_t>(std::min(bins - 1, static_cast<int>(f * bins)));
        const glm::dvec4 e(tf[i]);
        sum[bin] += glm::dvec4(glm::dvec3(e) * e.a, e.a);
        ++count[bin];
    }
    std::vector<glm::vec4> result(static_cast<std::size_t>(bins), glm::vec4(0.0f));
    for (std::size_t j = 0; j < result.size(); ++j) {
        if (count[j] > 0) {
            result[j] = glm::vec4(sum[j] / static_cast<double>(count[j]));
        } else if (!tf.empty()) {
            // More bins than TF entries: the entry at the bin centre.
            const double f = (static_cast<double>(j) + 0.5) / bins;
            const glm::vec4 e = tf[static_cast<std::size_t>(f * last + 0.5)];
            result[j] = glm::vec4(glm::vec3(e) * e.a, e.a);
        }
    }
    return result;
}

}  // namespace

std::vector<glm::vec4> computeEnvironmentTable(const ClusteredHistograms& histograms,
                                               std::span<const glm::vec4> voxelStepTf,
                                               double hemisphereMass, const LhistGlowMap& glow) {
    const int bins = histograms.bins;
    const int clusters = histograms.clusters;
    std::vector<glm::vec4> table(static_cast<std::size_t>(LHIST_TABLE_ROWS) * clusters,
                                 glm::vec4(0.0f));
    if (bins <= 0 || clusters <= 0 ||
        histograms.codebook.size() != static_cast<std::size_t>(bins) * clusters)
        return table;

    // Per-bin weights with the glow map and the normalisation folded in, so
    // the per-cluster work is one multiply-add of a vec4 per bin and row.
    const std::vector<glm::vec4> tau = binnedTf(voxelStepTf, bins);
    const bool glowing = glow.hMax > 1.0f && glow.high >= glow.low;
    const float invMass = static_cast<float>(1.0 / std::max(hemisphereMass, 1e-12));
    std::vector<glm::vec4> plain(tau.size());
    std::vector<glm::vec4> glowOnly(tau.size(), glm::vec4(0.0f));
    for (std::size_t j = 0; j < tau.size(); ++j) {
        const float centre = (static_cast<float>(j) + 0.5f) / static_cast<float>(bins);
        const bool inMap = glowing && centre >= glow.low && centre <= glow.high;
        const float h = inMap ? glow.hMax : 1.0f;
        // Section 4.4 modulates the summands of Eq. 4 (E_env), not Eq. 5:
        // glowing structures colour their surroundings more, occlude no more.
        plain[j] = glm::vec4(glm::vec3(tau[j]) * h, tau[j].a) * invMass;
        if (inMap) glowOnly[j] = tau[j] * invMass;  // h' = 1 inside the map, 0 outside
    }

    for (int c = 0; c < clusters; ++c) {
        const float* row = histograms.codebook.data() + static_cast<std::size_t>(c) * bins;
        glm::vec4 environment(0.0f);
        for (int j = 0; j < bins; ++j) environment += row[j] * plain[static_cast<std::size_t>(j)];
        table[static_cast<std::size_t>(c)] = environment;
        if (glowing) {
            glm::vec4 g(0.0f);
            for (int j = 0; j < bins; ++j) g += row[j] * glowOnly[static_cast<std::size_t>(j)];
            table[static_cast<std::size_t>(clusters + c)] = g;
        }
    }
    return table;
}

std::shared_ptr<LhistTableTexture> LhistTableTexture::build(const ClusteredHistograms& histograms,
                                                            std::span<const glm::vec4> voxelStepTf,
                                                            double hemisphereMass,
                                                            const LhistGlowMap& glow) {
    auto result = std::make_shared<LhistTableTexture>();
    const auto start = std::chrono::steady_clock::now();
    result->mTable = computeEnvironmentTable(histograms, voxelStepTf, hemisphereMass, glow);
    result->mComputeMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    result->mClusters = std::max(histograms.clusters, 1);
    if (histograms.clusters <= 0) result->mTable.assign(LHIST_TABLE_ROWS, glm::vec4(0.0f));
    result->mTexture = createTexture(GL_TEXTURE_2D);
    const GLuint id = result->mTexture.id();
    glTextureStorage2D(id, 1, GL_RGBA32F, result->mClusters, LHIST_TABLE_ROWS);
    glTextureSubImage2D(id, 0, 0, 0, result->mClusters, LHIST_TABLE_ROWS, GL_RGBA, GL_FLOAT,
                        result->mTable.data());
    glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return result;
}

std::shared_ptr<LhistClusterIdTexture> LhistClusterIdTexture::build(
    const ClusteredHistograms& histograms) {
    auto result = std::make_shared<LhistClusterIdTexture>();
    result->mDims = histograms.dims;
    const std::size_t voxels =
        static_cast<std::size_t>(histograms.dims.x) * histograms.dims.y * histograms.dims.z;
    std::vector<std::uint16_t> interleaved(2 * voxels, 0);
    if (histograms.forwardIds.size() == voxels && histograms.backwardIds.size() == voxels) {
        for (std::size_t i = 0; i < voxels; ++i) {
            interleaved[2 * i] = histograms.forwardIds[i];
            interleaved[2 * i + 1] = histograms.backwardIds[i];
        }
    }
    result->mTexture = createTexture(GL_TEXTURE_3D);
    const GLuint id = result->mTexture.id();
    const glm::ivec3 d = glm::max(histograms.dims, glm::ivec3(1));
    glTextureStorage3D(id, 1, GL_RG16UI, d.x, d.y, d.z);
    if (voxels > 0) {
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        glTextureSubImage3D(id, 0, 0, 0, 0, d.x, d.y, d.z, GL_RG_INTEGER, GL_UNSIGNED_SHORT,
                            interleaved.data());
        glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    }
    glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return result;
}

}  // namespace obscura
