#pragma once
// The interface every illumination method implements (docs/methods/baselines.md, "Method modules"):
// its parameters with ranges, the GPU structures it needs and what
// invalidates each, and the passes that draw a frame.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "obscura/render/FrameTarget.h"
#include "obscura/render/MethodParameters.h"
#include "obscura/util/Result.h"

namespace obscura {

class RenderContext;

// What a change of the scene invalidates.
enum InvalidatedBy : unsigned {
    INVALIDATED_BY_VOLUME = 1u << 0,
    INVALIDATED_BY_TRANSFER_FUNCTION = 1u << 1,
    INVALIDATED_BY_LIGHT = 1u << 2,
    INVALIDATED_BY_CAMERA = 1u << 3,
    INVALIDATED_BY_VIEWPORT = 1u << 4,
    INVALIDATED_BY_PARAMETERS = 1u << 5,
    INVALIDATED_BY_STEP = 1u << 6,
};

struct StructureDeclaration {
    std::string name;
    unsigned invalidatedBy = 0;
    std::string memory;  // how the footprint scales, e.g. "4 B/voxel"
};

class RenderMethod {
  public:
    virtual ~RenderMethod() = default;
    virtual std::string_view name() const = 0;
    virtual std::string_view description() const = 0;
    virtual const std::vector<ParameterSpec>& parameters() const = 0;
    virtual std::vector<StructureDeclaration> structures() const = 0;
    // Whether the method draws Scene::meshes (docs/meshes.md); the renderer
    // rejects a scene with meshes for one that does not.
    virtual bool drawsMeshes() const { return false; }
    // Whether a band of rows (Scene::rows) can be drawn on its own: true for
    // methods whose every pixel is its own ray, drawn by drawRaycast straight
    // into the frame target, so that the bands of a frame put together are
    // the whole frame's pixels exactly. Screen-space passes (blurs, buffers
    // of another size, slice-by-slice compositing) read across a band's
    // border and say false.
    virtual bool supportsTiles() const { return false; }
    // Whether a range of the sweep (Scene::sweep) can be drawn on its own:
    // the method keeps the sweep's targets per requester between ranges,
    // until the sweep ends or forget() is called, and says how far it got
    // (RenderContext::noteSweep).
    virtual bool supportsSweeps() const { return false; }
    // Frees what the method keeps for `requester`'s frame in progress (a
    // sweep): the frame was dropped, or the session left. GL thread only.
    virtual void forget(std::uint64_t /*requester*/) {}
    // The session left: frees everything the method keeps for `requester`
    // (its frame in progress and what outlasts frames, such as a build in
    // steps). GL thread only.
    virtual void depart(std::uint64_t requester) { forget(requester); }
    // Draws into `target` (already sized to the viewport). The context gives
    // the scene, the structure cache and the shared programs.
    virtual Status render(RenderContext& context, FrameTarget& target) = 0;

    // name, description, parameter schema and structures, for `welcome`.
    nlohmann::json describe() const;
};

std::vector<std::unique_ptr<RenderMethod>> createBuiltinMethods();

}  // namespace obscura
