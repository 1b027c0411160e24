#pragma once
// GPU time of a span of commands through GL timestamp queries.
#include "obscura/gpu/GlObjects.h"

namespace obscura {

class GpuTimer {
  public:
    GpuTimer();
    void begin();
    void end();
    // Waits for the result; milliseconds of GPU time between begin() and end().
    double elapsedMs() const;

  private:
    GlQuery mBegin;
    GlQuery mEnd;
    bool mActive = false;
};

}  // namespace obscura
