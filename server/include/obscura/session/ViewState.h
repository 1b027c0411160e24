#pragma once
// Everything one session's frames depend on, as the session last set it. The
// session owns and edits it on its strand; the render thread gets copies.
#include <cstdint>
#include <memory>
#include <string>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "obscura/protocol/ClientMessages.h"
#include "obscura/render/Camera.h"
#include "obscura/render/Scene.h"
#include "obscura/render/TransferFunction.h"
#include "obscura/volume/Volume.h"

namespace obscura {

class BrickedVolume;

struct ViewState {
    std::shared_ptr<const Volume> volume;
    std::uint64_t volumeId = 0;
    // A large dataset's brick pyramid (Scene::bricked); `volume` is its proxy.
    std::shared_ptr<BrickedVolume> bricked;
    // Label volume opened with the dataset (open_dataset `labels`), or null.
    std::shared_ptr<const Volume> labels;
    std::uint64_t labelsId = 0;
    TransferFunction transferFunction;
    Camera camera;
    // Kept in protocol form: camera-space lights follow the camera, so they
    // become world-space only when a frame is built.
    protocol::SetLight light;
    std::string method = "phong";
    nlohmann::json parameters = nlohmann::json::object();  // validated, defaults filled in
    glm::ivec2 viewport{512, 512};
    protocol::SetQuality quality;
    std::vector<MeshInstance> meshes;  // add_mesh / remove_mesh (docs/meshes.md)
    // The slice views' planes in the 3D view, while set_overlays has
    // slice_planes on (OverlayHandlers.cpp); empty otherwise.
    std::vector<PlaneOutline> planeOutlines;
};

}  // namespace obscura
