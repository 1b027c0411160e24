#pragma once
// A decoded message plus the paths of fields it carried that this version
// does not know. Unknown fields are ignored, not refused, so a newer peer can
// add optional fields without breaking an older one; the list lets the
// receiver log them (PROTOCOL.md "Unknown fields").
#include <string>
#include <vector>

namespace obscura::protocol {

template <typename M>
struct Decoded {
    M message;
    std::vector<std::string> unknownFields;  // e.g. "colour", "orbit.roll"
};

}  // namespace obscura::protocol
