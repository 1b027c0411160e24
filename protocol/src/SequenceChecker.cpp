#include "obscura/protocol/SequenceChecker.h"

#include <string>

namespace obscura::protocol {

Expected<void> SequenceChecker::accept(std::uint32_t seq) {
    if (mLast && seq <= *mLast)
        return DecodeError{ErrorCode::BadValue, "seq",
                           "seq " + std::to_string(seq) + " does not increase (last " +
                               std::to_string(*mLast) + ")",
                           seq};
    mLast = seq;
    return {};
}

}  // namespace obscura::protocol
