#include "render/lighting/MdosKernel.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace obscura {

ConeSection coneSection(float sliceDistance, float aperture, float tilt) {
    const float d = sliceDistance;
    ConeSection s;
    s.radius = d * std::tan(aperture) / std::cos(tilt);
    // Generators at tilt +- aperture from the plane normal meet the plane at
    // d tan(tilt +- aperture); the axis at d tan(tilt). Equal to the law-of-
    // sines forms of Eqs. 3 and 4, a_{1,2} = R cos(theta) / cos(alpha +- theta).
    s.axisOffset = d * std::tan(tilt);
    s.farSide = d * std::tan(tilt + aperture) - s.axisOffset;
    s.nearSide = s.axisOffset - d * std::tan(tilt - aperture);
    s.semiMajor = 0.5f * (s.farSide + s.nearSide);
    s.centreOffset = 0.5f * (s.farSide - s.nearSide);
    // The circle k: the cone's cross-section perpendicular to its axis
    // through C. Its centre S lies |OC| sin(alpha) further along the axis than
    // O (radius R' = R + dR, dR = |OS| tan(theta)) and |OC| cos(alpha) from C;
    // its chord through C normal to the tilt plane is the minor axis.
    const float alongAxis = s.centreOffset * std::sin(tilt);
    const float widened = s.radius + alongAxis * std::tan(aperture);
    const float fromAxis = s.centreOffset * std::cos(tilt);
    s.semiMinor = std::sqrt(std::max(widened * widened - fromAxis * fromAxis, 0.0f));
    return s;
}

float maxTilt(float aperture) {
    const float margin = std::numbers::pi_v<float> / 180.0f;  // 1 degree
    return std::max(0.0f, std::numbers::pi_v<float> / 2.0f - aperture - margin);
}

float kernelWeight(const ConeSection& s, float x, float y, KernelFalloff falloff) {
    // (x - k c)^2 / (k A)^2 + y^2 / (k B)^2 = 1, c = |OC|:
    // k^2 B^2 (c^2 - A^2) - 2 k x c B^2 + x^2 B^2 + y^2 A^2 = 0.
    const double a = s.semiMajor;
    const double b = s.semiMinor;
    const double c = s.centreOffset;
    if (a <= 0.0 || b <= 0.0) return (x == 0.0f && y == 0.0f) ? 1.0f : 0.0f;
    const double qa = b * b * (c * c - a * a);  // < 0: O lies inside the section
    const double qb = -2.0 * x * c * b * b;
    const double qc = static_cast<double>(x) * x * b * b + static_cast<double>(y) * y * a * a;
    const double discriminant = std::max(qb * qb - 4.0 * qa * qc, 0.0);
    const double k = (-qb - std::sqrt(discriminant)) / (2.0 * qa);  // the larger root
    if (k > 1.0) return 0.0f;
    if (falloff == KernelFalloff::Linear) return static_cast<float>(1.0 - k);
    constexpr double sigma = 0.4;
    return static_cast<float>(std::exp(-k * k / (2.0 * sigma * sigma)));
}

std::vector<KernelTap> buildKernel(const ConeSection& s, glm::vec2 lightDirection, int taps,
                                   KernelFalloff falloff) {
    taps = std::clamp(taps, 1, 9);
    const glm::vec2 major = glm::length(lightDirection) > 1e-6f ? glm::normalize(lightDirection)
                                                                : glm::vec2(1.0f, 0.0f);
    const glm::vec2 minor(-major.y, major.x);
    std::vector<KernelTap> kernel;
    float total = 0.0f;
    const float width = s.farSide + s.nearSide;
    for (int j = 0; j < taps; ++j) {
        for (int i = 0; i < taps; ++i) {
            const float x = -s.nearSide + (static_cast<float>(i) + 0.5f) / taps * width;
            const float y = s.semiMinor * (2.0f * (static_cast<float>(j) + 0.5f) / taps - 1.0f);
            const float w = kernelWeight(s, x, y, falloff);
            if (w <= 0.0f) continue;
            kernel.push_back({(s.axisOffset + x) * major + y * minor, w});
            total += w;
        }
    }
    if (kernel.empty() || total <= 0.0f) return {{s.axisOffset * major, 1.0f}};
    for (KernelTap& t : kernel) t.weight /= total;
    return kernel;
}

std::vector<KernelTap> reduceKernel(const std::vector<KernelTap>& kernel, glm::vec2 major,
                                    int binsMajor, int binsMinor) {
    if (kernel.empty()) return {};
    const glm::vec2 minor(-major.y, major.x);
    glm::vec2 lo(1e30f);
    glm::vec2 hi(-1e30f);
    for (const KernelTap& t : kernel) {
        const glm::vec2 q(glm::dot(t.offset, major), glm::dot(t.offset, minor));
        lo = glm::min(lo, q);
        hi = glm::max(hi, q);
    }
    const glm::ivec2 bins(std::max(binsMajor, 1), std::max(binsMinor, 1));
    const glm::vec2 size = glm::max(hi - lo, glm::vec2(1e-12f));
    std::vector<glm::vec3> sums(static_cast<std::size_t>(bins.x * bins.y), glm::vec3(0.0f));
    for (const KernelTap& t : kernel) {
        const glm::vec2 q(glm::dot(t.offset, major), glm::dot(t.offset, minor));
        const glm::ivec2 b =
            glm::min(glm::ivec2((q - lo) / size * glm::vec2(bins)), bins - glm::ivec2(1));
        glm::vec3& sum = sums[static_cast<std::size_t>(b.y * bins.x + b.x)];
        sum += glm::vec3(t.weight * t.offset, t.weight);
    }
    std::vector<KernelTap> reduced;
    for (const glm::vec3& sum : sums)
        if (sum.z > 0.0f) reduced.push_back({glm::vec2(sum) / sum.z, sum.z});
    return reduced;
}

float kernelExtent(const std::vector<KernelTap>& kernel, glm::vec2 axis) {
    float lo = 1e30f;
    float hi = -1e30f;
    for (const KernelTap& t : kernel) {
        lo = std::min(lo, glm::dot(t.offset, axis));
        hi = std::max(hi, glm::dot(t.offset, axis));
    }
    return kernel.empty() ? 0.0f : hi - lo;
}

}  // namespace obscura
