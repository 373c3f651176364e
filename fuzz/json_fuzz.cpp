// libFuzzer target for the strict JSON parser (core/json.cpp), which reads summary.json back.
// json::ParseError is the only legitimate refusal. Properties: whatever parses is written
// (pretty and compact) as text that parses again to an equal value, and writing is
// deterministic. Anything else (crash, sanitizer report, other exception, hang) is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "core/json.hpp"

namespace {
[[noreturn]] void finding(const char* what, const std::string& text) {
    std::fprintf(stderr, "json_fuzz: %s\n--- text:\n%s\n", what, text.c_str());
    std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    namespace json = bedwave::json;
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    json::Value v;
    try {
        v = json::parse(text);
    } catch (const json::ParseError&) {
        return 0;
    }
    for (int indent : {0, 2}) {
        const std::string out = json::dump(v, indent);
        json::Value back;
        try {
            back = json::parse(out);
        } catch (const json::ParseError& e) {
            finding(e.what(), out);
        }
        if (!(back == v)) finding("round trip changed the value", out);
        if (json::dump(back, indent) != out) finding("writing is not deterministic", out);
    }
    return 0;
}
