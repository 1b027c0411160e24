#include "volume/XmlScanner.h"

#include <cctype>

namespace obscura::loader {

const std::string* XmlTag::attribute(const std::string& key) const {
    const auto it = attributes.find(key);
    return it == attributes.end() ? nullptr : &it->second;
}

namespace {
bool isNameChar(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == ':' || c == '-' ||
           c == '.';
}
}  // namespace

std::optional<XmlTag> XmlScanner::next() {
    while (true) {
        const std::size_t lt = mText.find('<', mPos);
        if (lt == std::string_view::npos) {
            mPos = mText.size();
            return std::nullopt;
        }
        if (mText.substr(lt, 4) == "<!--") {
            const std::size_t close = mText.find("-->", lt + 4);
            if (close == std::string_view::npos) {
                mError = "unterminated comment";
                return std::nullopt;
            }
            mPos = close + 3;
            continue;
        }
        if (mText.substr(lt, 2) == "<?" || mText.substr(lt, 2) == "<!") {
            const std::size_t close = mText.find('>', lt);
            if (close == std::string_view::npos) {
                mError = "unterminated declaration";
                return std::nullopt;
            }
            mPos = close + 1;
            continue;
        }
        XmlTag tag;
        tag.begin = lt;
        std::size_t p = lt + 1;
        if (p < mText.size() && mText[p] == '/') {
            tag.closing = true;
            ++p;
        }
        while (p < mText.size() && isNameChar(mText[p])) tag.name.push_back(mText[p++]);
        if (tag.name.empty()) {
            mError = "malformed tag at offset " + std::to_string(lt);
            return std::nullopt;
        }
        while (true) {
            while (p < mText.size() && std::isspace(static_cast<unsigned char>(mText[p]))) ++p;
            if (p >= mText.size()) {
                mError = "unterminated tag <" + tag.name;
                return std::nullopt;
            }
            if (mText[p] == '>') {
                ++p;
                break;
            }
            if (mText[p] == '/' && p + 1 < mText.size() && mText[p + 1] == '>') {
                tag.selfClosing = true;
                p += 2;
                break;
            }
            std::string key;
            while (p < mText.size() && isNameChar(mText[p])) key.push_back(mText[p++]);
            while (p < mText.size() && std::isspace(static_cast<unsigned char>(mText[p]))) ++p;
            if (key.empty() || p >= mText.size() || mText[p] != '=') {
                mError = "malformed attribute in <" + tag.name + ">";
                return std::nullopt;
            }
            ++p;
            while (p < mText.size() && std::isspace(static_cast<unsigned char>(mText[p]))) ++p;
            if (p >= mText.size() || (mText[p] != '"' && mText[p] != '\'')) {
                mError = "unquoted attribute " + key + " in <" + tag.name + ">";
                return std::nullopt;
            }
            const char quote = mText[p++];
            const std::size_t close = mText.find(quote, p);
            if (close == std::string_view::npos) {
                mError = "unterminated attribute " + key + " in <" + tag.name + ">";
                return std::nullopt;
            }
            tag.attributes[key] = std::string(mText.substr(p, close - p));
            p = close + 1;
        }
        tag.end = p;
        mPos = p;
        return tag;
    }
}

}  // namespace obscura::loader
