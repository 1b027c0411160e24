#pragma once
// Ids of long tasks (uploads, preprocessing) as `progress` messages carry
// them: one counter for the whole process, so two kinds of task never share
// an id a client could confuse. Id 0 is progressive refinement (PROTOCOL.md).
#include <atomic>
#include <cstdint>

namespace obscura {

inline std::uint32_t nextTaskId() {
    static std::atomic<std::uint32_t> next{1};
    std::uint32_t id = next.fetch_add(1);
    while (id == 0) id = next.fetch_add(1);  // after wrap-around
    return id;
}

}  // namespace obscura
