// JSON for summary.json, sweep.json and the tests that read them back: nlohmann::ordered_json
// (Debian nlohmann-json3-dev), plus the few things the project needs on top of it.
//
// - ordered_json keeps keys in insertion order (summary.json reads in the order it was written).
// - Integers stay exact 64-bit integers (particle and step counts); doubles are written in a
//   form that reads back to the same bits; NaN and +-inf have no JSON form and are written as
//   null (a missing measurement), read back with number_or_nan().
// - parse() is nlohmann's strict RFC 8259 parser (no comments, trailing commas, NaN literals,
//   invalid UTF-8) with two more refusals: duplicate keys (nlohmann keeps the last silently)
//   and nesting deeper than kMaxDepth. Errors are json::ParseError naming the offset or path.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace bedwave::json {

using Value = nlohmann::ordered_json;

class ParseError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// Parse one JSON text (surrounding whitespace allowed, nothing else).
inline constexpr int kMaxDepth = 256;
Value parse(std::string_view text);
// Read + parse; the ParseError message starts with the path (std::runtime_error if unreadable).
Value parse_file(const std::string& path);

// Serialise: indent > 0 pretty, otherwise compact on one line; no trailing newline. Invalid
// UTF-8 in a string is written as U+FFFD (nlohmann's dump() would throw), so a writer never
// produces a file the parser refuses.
std::string dump(const Value& v, int indent = 2);
// dump + newline to a file; std::runtime_error naming the path on failure.
void write_file(const std::string& path, const Value& v);

// Member `key` of an object, or nullptr (also when v is not an object).
const Value* find(const Value& v, std::string_view key);
// Nested member by a dotted path ("dem.wave.speed"), or nullptr if any step is missing.
const Value* find_path(const Value& v, std::string_view dotted);
// The same, throwing std::out_of_range naming the path and the missing member.
const Value& at_path(const Value& v, std::string_view dotted);

// A number, or NaN for null (how a written NaN reads back); nlohmann type_error otherwise.
double number_or_nan(const Value& v);
// Member `key` as a number; NaN when it is missing, null or not a number (also when v is not an
// object). For readers of summaries, where a missing measurement is not an error.
double number_at(const Value& v, std::string_view key);

}  // namespace bedwave::json
