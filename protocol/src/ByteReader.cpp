#include "obscura/protocol/ByteReader.h"

namespace obscura::protocol {

std::uint64_t ByteReader::read(std::size_t size) {
    if (mFailed || remaining() < size) {
        mFailed = true;
        return 0;
    }
    // Assembled byte by byte: independent of host byte order and alignment.
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < size; ++i) v |= std::uint64_t{mBytes[mPosition + i]} << (8 * i);
    mPosition += size;
    return v;
}

std::span<const std::uint8_t> ByteReader::bytes(std::size_t count) {
    if (mFailed || remaining() < count) {
        mFailed = true;
        return {};
    }
    const auto out = mBytes.subspan(mPosition, count);
    mPosition += count;
    return out;
}

void ByteWriter::write(std::uint64_t v, std::size_t size) {
    for (std::size_t i = 0; i < size; ++i) mData.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

void ByteWriter::bytes(std::span<const std::uint8_t> data) {
    mData.insert(mData.end(), data.begin(), data.end());
}

}  // namespace obscura::protocol
