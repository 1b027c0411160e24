// The background services of the process's methods. As RenderMethod.cpp
// lists every method, this lists every method's service; today only lhist
// has one (its preprocessing store).
#include <cstdlib>

#include "obscura/render/BackgroundTasks.h"
#include "render/lhist/LhistAccess.h"

namespace obscura {

std::filesystem::path defaultServiceCacheDirectory(std::string_view name) {
    if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg != nullptr && *xdg != '\0')
        return std::filesystem::path(xdg) / "obscura" / name;
    if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0')
        return std::filesystem::path(home) / ".cache" / "obscura" / name;
    return {};
}

std::shared_ptr<BackgroundServices> BackgroundServices::create(
    const BackgroundServiceOptions& options) {
    auto services = std::make_shared<BackgroundServices>();
    addLhistStore(*services, options);
    return services;
}

}  // namespace obscura
