#pragma once
// Small text helpers shared by the report and chart writers.
#include <string>

namespace obscura {

// Escapes <, >, & and " for HTML and SVG text and attributes.
std::string escapeMarkup(const std::string& text);

// A file-name-safe tag: letters, digits, '-' and '_' kept, the rest '_'.
std::string fileTag(std::string text);

}  // namespace obscura
