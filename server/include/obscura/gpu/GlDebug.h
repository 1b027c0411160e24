#pragma once
// GL error reporting: KHR_debug messages go to the log in debug contexts.
namespace obscura {

// Installs a KHR_debug callback on the current context (errors -> spdlog).
void installGlDebugCallback();

// Logs and returns the number of pending glGetError() codes; `where` names the call site.
int drainGlErrors(const char* where);

}  // namespace obscura
