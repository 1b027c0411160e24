#pragma once
// obscura-cli --bench --encoding NAME: one session streams an orbit in
// encoding NAME (jpeg, png, h264; interactive frames at the full viewport);
// every frame is decoded as it arrives (timed). A second session then
// renders the same states raw, and each decoded frame is compared with its
// raw twin (SSIM). Both sessions are set up before their dataset opens
// and wait for every frame, so their interactive frames get the same
// jitter seeds: a lossless encoding scores SSIM 1. Last line:
//   stream encoding=NAME bytes_per_frame=X encode_ms=Y decode_ms=D
//          latency_median_ms=Z latency_p95_ms=P ssim=S
#include <ostream>

#include "HeavyClient.h"
#include "LatencyBench.h"
#include "obscura/client/Client.h"

namespace obscura::cli {

// `measured` is connected and greeted with h264 among its hello.encodings;
// the reference session connects to `endpoint`. False when a session fails.
bool runStreamBench(client::Client& measured, const Endpoint& endpoint, const BenchOptions& options,
                    std::ostream& out);

}  // namespace obscura::cli
