#pragma once
// The server's transfer-function presets (render/presets/*.json, compiled
// in): the one list that obscura-render's --tf, a session's dataset default
// and every client (list_presets) draw on.
#include <string>
#include <vector>

#include "obscura/render/TransferFunction.h"
#include "obscura/util/Result.h"
#include "obscura/volume/Volume.h"

namespace obscura {

struct TfPresetInfo {
    std::string name;
    std::string description;      // one line for a menu
    std::string modality;         // "CT", "MR", or empty: any
    bool dataDomain = false;      // point values in data units (HU), else [0,1] of the range
    std::vector<TfPoint> points;  // as in the file (sorted), not normalised
};

// Every built-in preset in menu order (the embedding order). Parsed on each
// call; an unparsable embedded preset is an error naming it.
Result<std::vector<TfPresetInfo>> builtInPresets();

// The preset a freshly opened volume gets: "cornell" for the Cornell box
// demos, "ct-skin-bone" for CT in Hounsfield units (its range reaches air,
// below -500), "ct-bone" for other CT (e.g. rescaled to 0..255),
// "mri-brain" for MR, "generic" otherwise.
std::string defaultPresetFor(const Volume& volume);

}  // namespace obscura
