#pragma once
// Confines draws to the scene's band of rows (Scene::rows; GL rows count
// from the bottom) and turns the scissor test off again on exit. Shared by
// the ray cast and the passes drawn after a method (plane outlines), so a
// frame drawn in bands gets every pixel exactly as drawn whole.
#include "obscura/gpu/GlObjects.h"
#include "obscura/render/FrameTarget.h"
#include "obscura/render/Scene.h"

namespace obscura {

class BandScissor {
  public:
    BandScissor(const Scene& scene, const FrameTarget& target) : mOn(!scene.rows.whole()) {
        if (!mOn) return;
        glEnable(GL_SCISSOR_TEST);
        glScissor(0, target.height() - scene.rows.end, target.width(),
                  scene.rows.end - scene.rows.begin);
    }
    ~BandScissor() {
        if (mOn) glDisable(GL_SCISSOR_TEST);
    }
    BandScissor(const BandScissor&) = delete;
    BandScissor& operator=(const BandScissor&) = delete;

  private:
    bool mOn;
};

}  // namespace obscura
