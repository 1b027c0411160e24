#pragma once
// Bounds-checked little-endian reader over a byte span: every read either
// succeeds entirely or sets the failed state and returns zero, so a decoder
// can read a whole header and check once, and can never overrun.
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace obscura::protocol {

class ByteReader {
  public:
    explicit ByteReader(std::span<const std::uint8_t> bytes) : mBytes(bytes) {}

    std::uint8_t u8() { return static_cast<std::uint8_t>(read(1)); }
    std::uint16_t u16() { return static_cast<std::uint16_t>(read(2)); }
    std::uint32_t u32() { return static_cast<std::uint32_t>(read(4)); }
    std::uint64_t u64() { return read(8); }
    // The next count bytes, or an empty span (and failed) if fewer remain.
    std::span<const std::uint8_t> bytes(std::size_t count);
    void skip(std::size_t count) { (void)bytes(count); }

    bool failed() const { return mFailed; }
    std::size_t position() const { return mPosition; }
    std::size_t remaining() const { return mBytes.size() - mPosition; }

  private:
    std::uint64_t read(std::size_t size);

    std::span<const std::uint8_t> mBytes;
    std::size_t mPosition = 0;
    bool mFailed = false;
};

// Little-endian writer into a growing buffer; the counterpart of ByteReader.
class ByteWriter {
  public:
    void u8(std::uint8_t v) { write(v, 1); }
    void u16(std::uint16_t v) { write(v, 2); }
    void u32(std::uint32_t v) { write(v, 4); }
    void u64(std::uint64_t v) { write(v, 8); }
    void bytes(std::span<const std::uint8_t> data);

    std::span<const std::uint8_t> data() const { return {mData.data(), mData.size()}; }
    std::vector<std::uint8_t> take() { return std::move(mData); }

  private:
    void write(std::uint64_t v, std::size_t size);
    std::vector<std::uint8_t> mData;
};

}  // namespace obscura::protocol
