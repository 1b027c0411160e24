#pragma once
// Incremental base64 decoding over a text span. Padding may occur in the
// middle: VTK XML writers encode an array's size header and its data as
// separate base64 runs, and decoding group by group handles both layouts.
#include <cstddef>
#include <string_view>

namespace obscura::loader {

class Base64Reader {
  public:
    explicit Base64Reader(std::string_view text) : mText(text) {}

    // Decodes exactly n bytes into dst; false when the text runs out or holds
    // a character outside the base64 alphabet.
    bool read(std::byte* dst, std::size_t n);

  private:
    bool decodeGroup();

    std::string_view mText;
    std::size_t mPos = 0;
    std::byte mPending[3]{};
    std::size_t mPendingCount = 0;
    std::size_t mPendingPos = 0;
};

}  // namespace obscura::loader
