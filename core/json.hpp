// A small JSON value, writer and strict parser (RFC 8259), for summary.json and for tests that
// read it back. No external library: the summary is small and its format is ours to control.
//
// - Objects keep insertion order (summary.json reads in the order it was written).
// - Numbers are doubles, or exact 64-bit integers when built from an integer type or parsed
//   from a token without fraction or exponent (particle and step counts stay exact).
// - The writer prints doubles in the shortest form that reads back to the same bits
//   (std::to_chars), so a value survives write + parse exactly; NaN and +-inf have no JSON
//   form and are written as null (a missing measurement, not a number).
// - The parser is strict: no comments, trailing commas, leading zeros, NaN/Infinity literals,
//   unescaped control characters, invalid UTF-8, lone surrogates or duplicate keys. Errors are
//   json::ParseError with the byte offset, line and column.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace bedwave::json {

class Value;
using Array = std::vector<Value>;
using Member = std::pair<std::string, Value>;
using Object = std::vector<Member>;  // insertion order; keys unique

// Lower-case enumerators: Array and Object are the container types above.
enum class Type { null, boolean, number, string, array, object };
const char* type_name(Type t);

// Wrong type or missing key on access. Names what was expected and what was found.
class TypeError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

class Value {
  public:
    Value() = default;  // null
    Value(std::nullptr_t) {}
    Value(bool b) : v_(b) {}
    Value(double x) : v_(x) {}
    Value(float x) : v_(static_cast<double>(x)) {}
    // Any integer type other than bool is stored exactly as int64 (unsigned values above
    // INT64_MAX fall back to double).
    template <class I, std::enable_if_t<std::is_integral_v<I> && !std::is_same_v<I, bool>, int> = 0>
    Value(I i) {
        if constexpr (std::is_unsigned_v<I> && sizeof(I) >= sizeof(std::int64_t)) {
            if (i > static_cast<I>(INT64_MAX)) {
                v_ = static_cast<double>(i);
                return;
            }
        }
        v_ = static_cast<std::int64_t>(i);
    }
    Value(const char* s) : v_(std::string(s)) {}
    Value(std::string s) : v_(std::move(s)) {}
    Value(std::string_view s) : v_(std::string(s)) {}
    Value(Array a) : v_(std::move(a)) {}
    Value(Object o) : v_(std::move(o)) {}
    // A numeric array from a vector of doubles (profiles, spectra).
    static Value from(const std::vector<double>& xs);

    static Value array() { return Value(Array{}); }
    static Value object() { return Value(Object{}); }

    Type type() const;
    bool is_null() const { return type() == Type::null; }
    bool is_bool() const { return type() == Type::boolean; }
    bool is_number() const { return type() == Type::number; }
    bool is_integer() const { return std::holds_alternative<std::int64_t>(v_); }
    bool is_string() const { return type() == Type::string; }
    bool is_array() const { return type() == Type::array; }
    bool is_object() const { return type() == Type::object; }

    // Typed access; TypeError if the value has another type.
    bool as_bool() const;
    double as_number() const;     // an integer converts to double
    std::int64_t as_int() const;  // TypeError unless an integer (or a double that is one)
    const std::string& as_string() const;
    const Array& as_array() const;
    Array& as_array();
    const Object& as_object() const;
    Object& as_object();
    // A number or null (null -> NaN): how a writer's NaN reads back.
    double as_number_or_nan() const;

    // Object access. operator[] turns a null into an object and appends a missing key (with a
    // null value); at() throws TypeError naming the key if missing; find() returns nullptr.
    Value& operator[](std::string_view key);
    const Value& at(std::string_view key) const;
    const Value* find(std::string_view key) const;
    bool contains(std::string_view key) const { return find(key) != nullptr; }
    // Nested object lookup by a dotted path, e.g. at_path("dem.wave.speed") in summary.json.
    // TypeError naming the path and the missing member if any step is absent or not an object.
    const Value& at_path(std::string_view dotted) const;

    // Array access (at() checks the index). push_back turns a null into an array.
    const Value& at(std::size_t i) const;
    void push_back(Value v);
    std::size_t size() const;  // elements of an array or members of an object, else 0

    friend bool operator==(const Value& a, const Value& b);

  private:
    std::variant<std::nullptr_t, bool, double, std::int64_t, std::string, Array, Object> v_ =
        nullptr;
};

// Serialise. indent > 0: pretty (members one per line, arrays of scalars on one line);
// indent == 0: compact, one line. Ends without a newline.
std::string dump(const Value& v, int indent = 2);

// Shortest decimal form of x that parses back to the same double ("null" for NaN/inf).
std::string format_number(double x);

class ParseError : public std::runtime_error {
  public:
    ParseError(const std::string& what, std::size_t offset, std::size_t line, std::size_t column)
        : std::runtime_error(what), offset_(offset), line_(line), column_(column) {}
    std::size_t offset() const { return offset_; }  // 0-based byte offset
    std::size_t line() const { return line_; }      // 1-based
    std::size_t column() const { return column_; }  // 1-based, in bytes
  private:
    std::size_t offset_, line_, column_;
};

// Parse one JSON text (surrounding whitespace allowed, nothing else). Nesting deeper than
// kMaxDepth is refused, so hostile input cannot exhaust the stack.
inline constexpr int kMaxDepth = 256;
Value parse(std::string_view text);

// Files: read + parse (ParseError message starts with the path); dump + newline + write
// (std::runtime_error naming the path on failure).
Value parse_file(const std::string& path);
void write_file(const std::string& path, const Value& v, int indent = 2);

}  // namespace bedwave::json
