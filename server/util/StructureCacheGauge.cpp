#include "obscura/util/StructureCacheStats.h"

#include <cctype>
#include <sstream>

#include "obscura/util/BrickStreamStats.h"

namespace obscura {
namespace {

// Kinds come from StructureKey (letters, digits, '-'); anything else is
// replaced so the label value needs no escaping.
std::string labelValue(const std::string& kind) {
    std::string out = kind;
    for (char& c : out)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
    return out;
}

}  // namespace

std::string StructureCacheGauge::prometheusText() const {
    const StructureCacheStats s = snapshot();
    std::ostringstream out;
    auto metric = [&](const char* name, const char* help, const char* type, std::uint64_t value) {
        out << "# HELP " << name << ' ' << help << "\n# TYPE " << name << ' ' << type << '\n'
            << name << ' ' << value << '\n';
    };
    metric("obscura_gpu_memory_budget_bytes", "Budget of the structure cache (LRU eviction above).",
           "gauge", s.budgetBytes);
    out << "# HELP obscura_gpu_resident_bytes Resident bytes of cached structures by kind.\n"
           "# TYPE obscura_gpu_resident_bytes gauge\n";
    for (const auto& [kind, bytes] : s.residentBytesByKind)
        out << "obscura_gpu_resident_bytes{kind=\"" << labelValue(kind) << "\"} " << bytes << '\n';
    metric("obscura_structure_cache_hits_total", "Structure lookups that found the structure.",
           "counter", s.hits);
    metric("obscura_structure_cache_misses_total", "Structure lookups that built it.", "counter",
           s.misses);
    metric("obscura_structure_cache_evictions_total", "Structures evicted under the budget.",
           "counter", s.evictions);
    // The bricked renderer's share of GPU memory and its streaming.
    out << BrickStreamStats::process().prometheusText();
    return out.str();
}

}  // namespace obscura
