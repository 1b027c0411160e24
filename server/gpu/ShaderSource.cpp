#include "obscura/gpu/ShaderSource.h"

#include <cctype>
#include <regex>
#include <set>
#include <sstream>

namespace obscura {
namespace {

struct Expander {
    std::span<const EmbeddedFile> files;
    ExpandedShader result;
    std::set<std::string, std::less<>> included;

    Status expand(std::string_view name, int depth, bool isRoot,
                  std::span<const ShaderDefine> defines) {
        if (depth > 16)
            return makeError("expandShader(): includes nested deeper than 16 at " +
                             std::string(name));
        const EmbeddedFile* file = findEmbeddedFile(files, name);
        if (file == nullptr)
            return makeError("expandShader(): no shader file " + std::string(name));
        const int number = static_cast<int>(result.files.size());
        result.files.emplace_back(name);
        included.emplace(name);

        std::istringstream in{std::string(file->contents)};
        std::string line;
        int lineNumber = 0;
        bool sawVersion = false;
        if (!isRoot) result.source += "#line 1 " + std::to_string(number) + "\n";
        while (std::getline(in, line)) {
            ++lineNumber;
            std::string_view trimmed(line);
            while (!trimmed.empty() && std::isspace(static_cast<unsigned char>(trimmed.front())))
                trimmed.remove_prefix(1);
            if (trimmed.starts_with("#version")) {
                if (!isRoot)
                    return makeError("expandShader(): " + std::string(name) +
                                     ": #version in an included file");
                result.source += line + "\n";
                for (const ShaderDefine& define : defines)
                    result.source += "#define " + define.name + " " + define.value + "\n";
                result.source +=
                    "#line " + std::to_string(lineNumber + 1) + " " + std::to_string(number) + "\n";
                sawVersion = true;
                continue;
            }
            if (trimmed.starts_with("#include")) {
                const auto open = trimmed.find('"');
                const auto close = trimmed.rfind('"');
                if (open == std::string_view::npos || close <= open)
                    return makeError("expandShader(): " + std::string(name) + ":" +
                                     std::to_string(lineNumber) + ": malformed #include");
                const std::string target(trimmed.substr(open + 1, close - open - 1));
                if (!included.contains(target)) {
                    if (Status s = expand(target, depth + 1, false, {}); !s) return s;
                }
                result.source +=
                    "#line " + std::to_string(lineNumber + 1) + " " + std::to_string(number) + "\n";
                continue;
            }
            result.source += line + "\n";
        }
        if (isRoot && !sawVersion)
            return makeError("expandShader(): " + std::string(name) + " has no #version line");
        return {};
    }
};

}  // namespace

Result<ExpandedShader> expandShader(std::span<const EmbeddedFile> files, std::string_view name,
                                    std::span<const ShaderDefine> defines) {
    Expander expander{files, {}, {}};
    if (Status s = expander.expand(name, 0, true, defines); !s) return s.error();
    return std::move(expander.result);
}

std::string ExpandedShader::annotateLog(std::string_view log) const {
    // Mesa: "0:12(5): error: ..."; NVIDIA: "0(12) : error ...".
    static const std::regex pattern(R"(^(\d+)(?::(\d+)\(\d+\)|\((\d+)\)))");
    std::istringstream in{std::string(log)};
    std::string line;
    std::string out;
    while (std::getline(in, line)) {
        std::smatch match;
        if (std::regex_search(line, match, pattern)) {
            const std::size_t index = std::stoul(match[1].str());
            const std::string lineNo = match[2].matched ? match[2].str() : match[3].str();
            if (index < files.size()) {
                out += files[index] + ":" + lineNo + ":" + match.suffix().str() + "\n";
                continue;
            }
        }
        out += line + "\n";
    }
    return out;
}

}  // namespace obscura
