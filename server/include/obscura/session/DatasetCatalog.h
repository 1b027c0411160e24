#pragma once
// The datasets a server offers: the built-in demos plus the loadable files
// directly inside --data DIR. Ids are catalog keys, never paths, so a client
// cannot name a file outside DIR. Loaded volumes are shared between sessions.
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "obscura/protocol/Types.h"
#include "obscura/util/Result.h"
#include "obscura/volume/Volume.h"

namespace obscura {

struct LoadedDataset {
    std::shared_ptr<const Volume> volume;
    std::uint64_t volumeId = 0;
    protocol::DatasetInfo info;
};

class DatasetCatalog {
  public:
    // dataDir empty: the demo volumes only.
    explicit DatasetCatalog(const std::filesystem::path& dataDir);

    std::vector<protocol::DatasetInfo> list() const;
    // Thread-safe; blocks while loading. "demo:phantom:32" picks a demo size.
    Result<LoadedDataset> open(const std::string& id);

  private:
    std::optional<std::string> sourceOf(const std::string& id) const;

    std::map<std::string, std::string> mEntries;  // id -> "demo:..." or file path
    mutable std::mutex mMutex;
    std::map<std::string, LoadedDataset> mLoaded;
};

protocol::DatasetInfo describeVolume(const std::string& id, const Volume& volume);

}  // namespace obscura
