#pragma once
// obscura-cli --bench --neighbours N (issue 16): how much N heavy clients on
// the same server slow the light client down. Measures the light client
// alone, starts the neighbours (HeavyClient.h), measures it again while they
// run, and ends with
//   fairness neighbours=N light_median_ms=X light_p95_ms=Y alone_median_ms=Z
//            ratio=R heavy_fps=F
// where ratio is X / Z and F the frames/s all neighbours received together
// during the second measurement.
#include <iosfwd>

#include "HeavyClient.h"
#include "LatencyBench.h"
#include "obscura/client/Client.h"

namespace obscura::cli {

struct FairnessOptions {
    int neighbours = 0;
    HeavyOptions heavy;
    int startSeconds = 60;  // how long the neighbours may take to get a first frame
};

// Prints both measurements, a line per neighbour and the fairness line
// last; false when the light session fails (no fairness line then) or a
// neighbour ended early (after the fairness line).
bool runFairnessBench(client::Client& light, const Endpoint& endpoint,
                      const BenchOptions& lightOptions, const FairnessOptions& options,
                      std::ostream& out);

}  // namespace obscura::cli
