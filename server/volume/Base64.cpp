#include "volume/Base64.h"

#include <array>
#include <cctype>

namespace obscura::loader {

namespace {
// 0..63 for alphabet characters, 64 for '=', 255 for anything else.
constexpr std::array<unsigned char, 256> makeTable() {
    std::array<unsigned char, 256> t{};
    for (auto& v : t) v = 255;
    constexpr std::string_view ALPHABET =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (std::size_t i = 0; i < ALPHABET.size(); ++i) {
        t[static_cast<unsigned char>(ALPHABET[i])] = static_cast<unsigned char>(i);
    }
    t[static_cast<unsigned char>('=')] = 64;
    return t;
}
constexpr std::array<unsigned char, 256> TABLE = makeTable();
}  // namespace

bool Base64Reader::decodeGroup() {
    unsigned char quad[4];
    std::size_t got = 0;
    while (got < 4 && mPos < mText.size()) {
        const auto c = static_cast<unsigned char>(mText[mPos++]);
        if (std::isspace(c)) continue;
        if (TABLE[c] == 255) return false;
        quad[got++] = TABLE[c];
    }
    if (got < 4) return false;
    if (quad[0] == 64 || quad[1] == 64) return false;
    const unsigned bits =
        (static_cast<unsigned>(quad[0]) << 18) | (static_cast<unsigned>(quad[1]) << 12) |
        (static_cast<unsigned>(quad[2] & 63) << 6) | static_cast<unsigned>(quad[3] & 63);
    mPending[0] = static_cast<std::byte>((bits >> 16) & 0xff);
    mPending[1] = static_cast<std::byte>((bits >> 8) & 0xff);
    mPending[2] = static_cast<std::byte>(bits & 0xff);
    mPendingCount = quad[2] == 64 ? 1 : quad[3] == 64 ? 2 : 3;
    mPendingPos = 0;
    return true;
}

bool Base64Reader::read(std::byte* dst, std::size_t n) {
    std::size_t done = 0;
    while (done < n) {
        if (mPendingPos == mPendingCount) {
            if (!decodeGroup()) return false;
        }
        while (mPendingPos < mPendingCount && done < n) dst[done++] = mPending[mPendingPos++];
    }
    return true;
}

}  // namespace obscura::loader
