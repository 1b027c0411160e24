#include "render/overlay/PlaneOutlinePass.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "render/BandScissor.h"
#include "render/RaycastPass.h"
#include "render/ShaderBindings.h"
#include "render/TransferFunctionTexture.h"
#include "render/VolumeTexture.h"

namespace obscura {

namespace {

constexpr int FLOATS_PER_VERTEX = 11;
constexpr float OUTLINE_OPACITY = 0.9f;

// The camera in the volume's local frame, where the outlines are, with the
// projection of makeRay() in common_ray.glsl inverted: a point's window
// pixel is where that shader's ray through the pixel passes it.
struct LocalCamera {
    glm::vec3 eye, forward, right, up;
    float tanHalfFovY = 0.0f;
    float orthoHalfHeight = 0.0f;
    bool orthographic = false;
    glm::vec2 viewport{1.0f};
    float nearDepth = 0.0f;

    explicit LocalCamera(const Scene& scene) {
        const glm::mat3 toLocal = glm::transpose(scene.volumeToWorld());
        eye = toLocal * scene.camera.eye;
        forward = toLocal * scene.camera.forward();
        right = toLocal * scene.camera.right();
        up = toLocal * scene.camera.trueUp();
        tanHalfFovY = std::tan(glm::radians(scene.camera.fovYDegrees) * 0.5f);
        orthographic = scene.camera.projection == Projection::Orthographic;
        orthoHalfHeight = scene.camera.orthoHeight * 0.5f;
        viewport = glm::vec2(scene.viewport);
        nearDepth = orthographic ? 0.0f : 1e-3f * std::max(scene.boundingRadius(), 1e-3f);
    }
    float depth(glm::vec3 p) const { return glm::dot(p - eye, forward); }
    glm::vec2 pixel(glm::vec3 p) const {
        const glm::vec3 d = p - eye;
        const float aspect = viewport.x / viewport.y;
        const float scale = orthographic ? orthoHalfHeight : depth(p) * tanHalfFovY;
        const glm::vec2 ndc(glm::dot(d, right) / (scale * aspect), glm::dot(d, up) / scale);
        return (ndc * 0.5f + 0.5f) * viewport;
    }
};

// Liang-Barsky: the part of segment a-b inside [lo, hi]^2, if any.
std::optional<std::pair<glm::vec2, glm::vec2>> clipToRect(glm::vec2 a, glm::vec2 b, glm::vec2 lo,
                                                          glm::vec2 hi) {
    float t0 = 0.0f, t1 = 1.0f;
    const glm::vec2 d = b - a;
    const float p[4] = {-d.x, d.x, -d.y, d.y};
    const float q[4] = {a.x - lo.x, hi.x - a.x, a.y - lo.y, hi.y - a.y};
    for (int i = 0; i < 4; ++i) {
        if (p[i] == 0.0f) {
            if (q[i] < 0.0f) return std::nullopt;
            continue;
        }
        const float r = q[i] / p[i];
        if (p[i] < 0.0f)
            t0 = std::max(t0, r);
        else
            t1 = std::min(t1, r);
        if (t0 > t1) return std::nullopt;
    }
    return std::make_pair(a + t0 * d, a + t1 * d);
}

void pushQuad(std::vector<float>& out, glm::vec2 pa, glm::vec2 pb, glm::vec3 a, glm::vec3 b,
              glm::vec3 colour, float w) {
    glm::vec2 along = pb - pa;
    const float length = glm::length(along);
    along = length > 1e-6f ? along / length : glm::vec2(1.0f, 0.0f);
    const glm::vec2 across(-along.y, along.x);
    // Extended by the half width at both ends, so corners close.
    const glm::vec2 c[4] = {pa - (along + across) * w, pa - (along - across) * w,
                            pb + (along + across) * w, pb + (along - across) * w};
    for (int i : {0, 1, 2, 0, 2, 3}) {
        const float v[FLOATS_PER_VERTEX] = {c[i].x, c[i].y, a.x,      a.y,      a.z,     b.x,
                                            b.y,    b.z,    colour.r, colour.g, colour.b};
        out.insert(out.end(), v, v + FLOATS_PER_VERTEX);
    }
}

}  // namespace

Status validatePlaneOutlines(std::span<const PlaneOutline> outlines) {
    if (outlines.size() > MAX_PLANE_OUTLINES)
        return makeError("plane outlines: at most " + std::to_string(MAX_PLANE_OUTLINES));
    for (const PlaneOutline& o : outlines) {
        if (o.polygon.size() < 3 || o.polygon.size() > MAX_OUTLINE_VERTICES)
            return makeError("plane outlines: 3 to " + std::to_string(MAX_OUTLINE_VERTICES) +
                             " vertices each");
        for (const glm::vec3& v : o.polygon)
            for (int i = 0; i < 3; ++i)
                if (!std::isfinite(v[i]) || std::abs(v[i]) > 1e6f)
                    return makeError("plane outlines: vertices must be finite, within 1e6 mm");
        for (int i = 0; i < 3; ++i)
            if (!(o.colour[i] >= 0.0f && o.colour[i] <= 1.0f))
                return makeError("plane outlines: colours must be in [0, 1]");
    }
    return {};
}

std::vector<float> outlineQuadVertices(const Scene& scene, float halfWidthPx) {
    const LocalCamera camera(scene);
    const glm::vec2 margin(halfWidthPx + 2.0f);
    std::vector<float> out;
    for (const PlaneOutline& outline : scene.planeOutlines) {
        const std::size_t n = outline.polygon.size();
        for (std::size_t i = 0; i < n; ++i) {
            const glm::vec3 a = outline.polygon[i];
            const glm::vec3 b = outline.polygon[(i + 1) % n];
            // The part in front of the near plane (depth is linear along the edge).
            const float da = camera.depth(a) - camera.nearDepth;
            const float db = camera.depth(b) - camera.nearDepth;
            if (da <= 0.0f && db <= 0.0f) continue;
            glm::vec3 front = a, back = b;
            if (da <= 0.0f) front = a + (b - a) * (da / (da - db));
            if (db <= 0.0f) back = a + (b - a) * (da / (da - db));
            auto clipped = clipToRect(camera.pixel(front), camera.pixel(back), -margin,
                                      camera.viewport + margin);
            if (!clipped) continue;
            pushQuad(out, clipped->first, clipped->second, a, b, outline.colour, halfWidthPx);
        }
    }
    return out;
}

Status drawPlaneOutlines(RenderContext& context, FrameTarget& target) {
    const Scene& scene = context.scene();
    // About 2 px wide up to 400 rows, then in proportion, so a large
    // screenshot shows them as a small one does.
    const float halfWidth = std::max(1.0f, static_cast<float>(scene.viewport.y) / 400.0f);
    const std::vector<float> vertices = outlineQuadVertices(scene, halfWidth);
    if (vertices.empty()) return {};
    auto program = context.programs().get(
        {{GL_VERTEX_SHADER, "outline_quad.vert"}, {GL_FRAGMENT_SHADER, "outline_occluded.frag"}});
    if (!program) return program.error();
    const GlProgram& p = **program;
    // Without a volume texture (out of memory) the outlines still show, on top.
    auto volume = context.volumeTexture();
    const auto tf = context.transferFunctionTexture();

    GlBuffer buffer = createBuffer();
    glNamedBufferStorage(buffer.id(), static_cast<GLsizeiptr>(vertices.size() * sizeof(float)),
                         vertices.data(), 0);
    GlVertexArray array = createVertexArray();
    glVertexArrayVertexBuffer(array.id(), 0, buffer.id(), 0, FLOATS_PER_VERTEX * sizeof(float));
    const GLint sizes[4] = {2, 3, 3, 3};
    GLuint offset = 0;
    for (GLuint attribute = 0; attribute < 4; ++attribute) {
        glEnableVertexArrayAttrib(array.id(), attribute);
        glVertexArrayAttribFormat(array.id(), attribute, sizes[attribute], GL_FLOAT, GL_FALSE,
                                  offset * sizeof(float));
        glVertexArrayAttribBinding(array.id(), attribute, 0);
        offset += static_cast<GLuint>(sizes[attribute]);
    }

    p.use();
    setRayUniforms(p, context, target);
    p.set("uOcclude", volume ? 1 : 0);
    p.set("uOpacity", OUTLINE_OPACITY);
    if (volume) {
        p.set("uValueScale", (*volume)->valueScale());
        p.set("uValueBias", (*volume)->valueBias());
        glBindTextureUnit(BINDING_VOLUME, (*volume)->texture().id());
    }
    p.set("uTfSize", static_cast<float>(TF_TABLE_SIZE));
    glBindTextureUnit(BINDING_TRANSFER_FUNCTION, tf->texture().id());

    target.bind();
    const BandScissor band(scene.rows, target);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glEnable(GL_BLEND);
    // Over the frame's colour; the frame's alpha (its opacity) is kept.
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE);
    glBindVertexArray(array.id());
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(vertices.size() / FLOATS_PER_VERTEX));
    glBindVertexArray(0);
    glDisable(GL_BLEND);
    glUseProgram(0);
    return {};
}

}  // namespace obscura
