#include "obscura/gpu/GpuTimer.h"

namespace obscura {

// Timestamps rather than GL_TIME_ELAPSED: elapsed queries cannot nest, and
// passes inside a timed span (structure builds) may time themselves.
GpuTimer::GpuTimer() : mBegin(createQuery(GL_TIMESTAMP)), mEnd(createQuery(GL_TIMESTAMP)) {}

void GpuTimer::begin() {
    glQueryCounter(mBegin.id(), GL_TIMESTAMP);
    mActive = true;
}

void GpuTimer::end() {
    if (!mActive) return;
    glQueryCounter(mEnd.id(), GL_TIMESTAMP);
    mActive = false;
}

double GpuTimer::elapsedMs() const {
    GLuint64 begin = 0, end = 0;
    glGetQueryObjectui64v(mBegin.id(), GL_QUERY_RESULT, &begin);
    glGetQueryObjectui64v(mEnd.id(), GL_QUERY_RESULT, &end);
    return end > begin ? static_cast<double>(end - begin) * 1e-6 : 0.0;
}

}  // namespace obscura
