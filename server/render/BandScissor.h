#pragma once
// Confines draws to a band of rows (the scene's, Scene::rows, or a pass's
// own, e.g. a band and its apron; GL rows count from the bottom) and turns
// the scissor test off again on exit. Shared by the ray cast, the methods'
// own passes and the passes drawn after a method (plane outlines), so a
// frame drawn in bands gets every pixel exactly as drawn whole.
#include "obscura/gpu/GlObjects.h"
#include "obscura/render/FrameTarget.h"
#include "obscura/render/Scene.h"

namespace obscura {

class BandScissor {
  public:
    BandScissor(const RowBand& rows, const FrameTarget& target) : mOn(!rows.whole()) {
        if (!mOn) return;
        glEnable(GL_SCISSOR_TEST);
        glScissor(0, target.height() - rows.end, target.width(), rows.end - rows.begin);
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
