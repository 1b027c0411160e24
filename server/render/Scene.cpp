#include "obscura/render/Scene.h"

#include <cmath>

namespace obscura {

Status RenderSettings::validate() const {
    if (!std::isfinite(stepVoxels) || stepVoxels < 0.05f || stepVoxels > 16.0f)
        return makeError("RenderSettings: step must be in [0.05, 16] voxels");
    if (!(terminationOpacity > 0.5f && terminationOpacity <= 1.0f))
        return makeError("RenderSettings: termination opacity must be in (0.5, 1]");
    if (!(passOffset >= 0.0f && passOffset < 1.0f))
        return makeError("RenderSettings: pass offset must be in [0, 1)");
    if (passFactor < 1 || passFactor > 16)
        return makeError("RenderSettings: pass factor must be in [1, 16]");
    if (minBrickLevel < 0 || minBrickLevel > 23)
        return makeError("RenderSettings: minimum brick level must be in [0, 23]");
    if (!(structureBudgetMs >= 0.0f && structureBudgetMs <= 60000.0f))
        return makeError("RenderSettings: structure budget must be in [0, 60000] ms");
    for (int i = 0; i < 3; ++i) {
        if (!std::isfinite(clipMin[i]) || !std::isfinite(clipMax[i]))
            return makeError("RenderSettings: clip box must be finite");
        if (clipMin[i] < 0.0f || clipMax[i] > 1.0f || clipMin[i] > clipMax[i])
            return makeError("RenderSettings: clip box must satisfy 0 <= min <= max <= 1");
    }
    for (int i = 0; i < 4; ++i)
        if (!std::isfinite(clipPlane[i]) || !std::isfinite(background[i]))
            return makeError("RenderSettings: clip plane and background must be finite");
    return {};
}

glm::vec3 Scene::boxSize() const {
    if (!volume) return glm::vec3(1.0f);
    return glm::vec3(glm::dvec3(volume->dims) * volume->spacing);
}

glm::vec3 Scene::toLightLocal() const {
    glm::vec3 toLight = -camera.forward();
    if (light.type == LightType::Directional) toLight = -glm::normalize(light.direction);
    if (light.type == LightType::Point) toLight = glm::normalize(light.position - camera.target);
    return glm::transpose(volumeToWorld()) * toLight;
}

glm::mat3 Scene::volumeToWorld() const {
    if (!volume || volume->modality == "synthetic") return glm::mat3(1.0f);
    // Columns: where the LPS axes go in world space.
    const glm::dmat3 worldFromPatient(glm::dvec3(1, 0, 0), glm::dvec3(0, 0, -1),
                                      glm::dvec3(0, 1, 0));
    // Gram-Schmidt so a slightly sheared header still gives a rotation.
    glm::dmat3 d = volume->direction;
    glm::dvec3 a = d[0], b = d[1], c = d[2];
    if (glm::length(a) < 1e-9 || glm::length(b) < 1e-9 || glm::length(c) < 1e-9)
        return glm::mat3(1.0f);
    a = glm::normalize(a);
    b = b - glm::dot(b, a) * a;
    if (glm::length(b) < 1e-9) return glm::mat3(1.0f);
    b = glm::normalize(b);
    c = c - glm::dot(c, a) * a - glm::dot(c, b) * b;
    if (glm::length(c) < 1e-9) return glm::mat3(1.0f);
    c = glm::normalize(c);
    return glm::mat3(worldFromPatient * glm::dmat3(a, b, c));
}

float Scene::boundingRadius() const {
    return 0.5f * glm::length(boxSize());
}

std::uint64_t volumeFingerprint(const Volume& volume) {
    std::uint64_t h = 1469598103934665603ull;
    auto mix = [&h](const void* data, std::size_t size) {
        const auto* bytes = static_cast<const unsigned char*>(data);
        for (std::size_t i = 0; i < size; ++i) {
            h ^= bytes[i];
            h *= 1099511628211ull;
        }
    };
    mix(&volume.dims, sizeof volume.dims);
    mix(&volume.spacing, sizeof volume.spacing);
    mix(&volume.type, sizeof volume.type);
    const std::size_t size = volume.voxels.size();
    mix(&size, sizeof size);
    // Every byte for small volumes, a strided sample of 1 M bytes for big ones.
    const std::size_t stride = size > (1u << 20) ? size / (1u << 20) : 1;
    for (std::size_t i = 0; i < size; i += stride) mix(&volume.voxels[i], 1);
    return h;
}

}  // namespace obscura
