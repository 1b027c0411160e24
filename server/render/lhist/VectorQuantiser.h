#pragma once
// LBG vector quantisation (Linde, Buzo, Gray 1980; ropinski2008 section
// 3.2) with the L2 metric: the codebook starts as the mean of the training
// vectors and grows by splitting every codeword (the ones with the largest
// distortion first when the target is not a power of two) into two slightly
// perturbed copies, each size refined by Lloyd passes (assign to the nearest
// codeword, move codewords to their members' mean). A codeword left without
// members takes the training vector farthest from its own codeword.
#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

namespace obscura {

class Codebook {
  public:
    Codebook() = default;
    Codebook(int dimension, std::vector<float> words);

    int dimension() const { return mDimension; }
    int size() const { return mDimension == 0 ? 0 : static_cast<int>(mWords.size() / mDimension); }
    const float* word(int c) const {
        return mWords.data() + static_cast<std::size_t>(c) * mDimension;
    }
    const std::vector<float>& words() const { return mWords; }

    // Index of the nearest codeword to v (L2) and its squared distance.
    // `guess` (a likely answer, e.g. a neighbour's) only speeds the search:
    // the partial-distance test stops summing a codeword's distance once it
    // exceeds the best so far. Ties go to the lower index.
    int nearest(const float* v, int guess, float* squaredDistance = nullptr) const;

    // Squared L2 distance from v to codeword c, summed in the order every
    // search uses, so that searches agree bit for bit on ties.
    float squaredDistance(const float* v, int c) const;

  private:
    int mDimension = 0;
    std::vector<float> mWords;
};

struct LbgOptions {
    int codewords = 256;
    int iterations = 12;  // Lloyd passes per codebook size (fewer once converged)
    int threads = 1;
    const std::atomic<bool>* cancelled = nullptr;
    // fraction of the training done, after each pass
    std::function<void(double)> progress;
};

struct LbgResult {
    Codebook codebook;
    // Mean squared distance of the training vectors to their codeword
    // after each Lloyd pass, in order (within one codebook size it never
    // increases).
    std::vector<double> distortion;
    std::vector<int> codebookSizeAtPass;  // the size during each pass
    bool cancelled = false;
};

// `training`: count x dimension floats, row-major. `weights` (empty, or one
// per vector): how many times each vector occurs, so that duplicates can be
// passed once (the result is that of the repeated set).
LbgResult trainLbg(const std::vector<float>& training, int dimension, const LbgOptions& options,
                   const std::vector<std::uint32_t>& weights = {});

}  // namespace obscura
