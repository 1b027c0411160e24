#pragma once
// A minimal XML tag scanner, enough for VTK XML files: it walks start/end
// tags with their attributes and skips declarations and comments. It is not a
// validating parser; it stops where binary appended data begins.
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace obscura::loader {

struct XmlTag {
    std::string name;
    std::map<std::string, std::string> attributes;
    bool closing = false;      // </Name>
    bool selfClosing = false;  // <Name/>
    std::size_t begin = 0;     // offset of '<'
    std::size_t end = 0;       // offset just past '>'

    const std::string* attribute(const std::string& key) const;
};

class XmlScanner {
  public:
    explicit XmlScanner(std::string_view text) : mText(text) {}
    // Next tag, or nullopt at the end of the text or on malformed markup
    // (then error() is non-empty).
    std::optional<XmlTag> next();
    const std::string& error() const { return mError; }
    std::size_t position() const { return mPos; }

  private:
    std::string_view mText;
    std::size_t mPos = 0;
    std::string mError;
};

}  // namespace obscura::loader
