#pragma once
// Enforces "seq strictly increases within a connection" (PROTOCOL.md "Inputs
// and seq"). Stateless decoders cannot; each session owns one of these.
#include <cstdint>
#include <optional>

#include "obscura/protocol/Expected.h"

namespace obscura::protocol {

class SequenceChecker {
  public:
    // bad_value (field "seq") when seq is not above the last accepted one;
    // a refused seq does not move the high-water mark.
    Expected<void> accept(std::uint32_t seq);
    std::optional<std::uint32_t> last() const { return mLast; }

  private:
    std::optional<std::uint32_t> mLast;
};

}  // namespace obscura::protocol
