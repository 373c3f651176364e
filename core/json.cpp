#include "core/json.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <unordered_set>

namespace bedwave::json {

const char* type_name(Type t) {
    switch (t) {
        case Type::null:
            return "null";
        case Type::boolean:
            return "bool";
        case Type::number:
            return "number";
        case Type::string:
            return "string";
        case Type::array:
            return "array";
        case Type::object:
            return "object";
    }
    return "?";
}

// ---- Value ---------------------------------------------------------------------------------

Value Value::from(const std::vector<double>& xs) {
    Array a;
    a.reserve(xs.size());
    for (double x : xs) a.emplace_back(x);
    return Value(std::move(a));
}

Type Value::type() const {
    switch (v_.index()) {
        case 0:
            return Type::null;
        case 1:
            return Type::boolean;
        case 2:
        case 3:
            return Type::number;
        case 4:
            return Type::string;
        case 5:
            return Type::array;
        default:
            return Type::object;
    }
}

namespace {
[[noreturn]] void wrong_type(Type want, Type got) {
    throw TypeError(std::string("json: expected ") + type_name(want) + ", found " + type_name(got));
}
}  // namespace

bool Value::as_bool() const {
    if (const auto* b = std::get_if<bool>(&v_)) return *b;
    wrong_type(Type::boolean, type());
}

double Value::as_number() const {
    if (const auto* d = std::get_if<double>(&v_)) return *d;
    if (const auto* i = std::get_if<std::int64_t>(&v_)) return static_cast<double>(*i);
    wrong_type(Type::number, type());
}

double Value::as_number_or_nan() const {
    if (is_null()) return std::numeric_limits<double>::quiet_NaN();
    return as_number();
}

std::int64_t Value::as_int() const {
    if (const auto* i = std::get_if<std::int64_t>(&v_)) return *i;
    if (const auto* d = std::get_if<double>(&v_)) {
        // 2^63 is exactly representable; anything in [-2^63, 2^63) with no fraction converts.
        if (std::trunc(*d) == *d && *d >= -9223372036854775808.0 && *d < 9223372036854775808.0) {
            return static_cast<std::int64_t>(*d);
        }
        throw TypeError("json: expected an integer, found " + format_number(*d));
    }
    wrong_type(Type::number, type());
}

const std::string& Value::as_string() const {
    if (const auto* s = std::get_if<std::string>(&v_)) return *s;
    wrong_type(Type::string, type());
}

const Array& Value::as_array() const {
    if (const auto* a = std::get_if<Array>(&v_)) return *a;
    wrong_type(Type::array, type());
}

Array& Value::as_array() {
    if (auto* a = std::get_if<Array>(&v_)) return *a;
    wrong_type(Type::array, type());
}

const Object& Value::as_object() const {
    if (const auto* o = std::get_if<Object>(&v_)) return *o;
    wrong_type(Type::object, type());
}

Object& Value::as_object() {
    if (auto* o = std::get_if<Object>(&v_)) return *o;
    wrong_type(Type::object, type());
}

Value& Value::operator[](std::string_view key) {
    if (is_null()) v_ = Object{};
    Object& o = as_object();
    for (auto& m : o) {
        if (m.first == key) return m.second;
    }
    o.emplace_back(std::string(key), Value());
    return o.back().second;
}

const Value* Value::find(std::string_view key) const {
    const auto* o = std::get_if<Object>(&v_);
    if (!o) return nullptr;
    for (const auto& m : *o) {
        if (m.first == key) return &m.second;
    }
    return nullptr;
}

const Value& Value::at(std::string_view key) const {
    const Object& o = as_object();
    for (const auto& m : o) {
        if (m.first == key) return m.second;
    }
    throw TypeError("json: missing key '" + std::string(key) + "'");
}

const Value& Value::at_path(std::string_view dotted) const {
    const Value* v = this;
    std::size_t start = 0;
    for (;;) {
        const std::size_t dot = dotted.find('.', start);
        const std::string_view key =
            dotted.substr(start, dot == std::string_view::npos ? dotted.npos : dot - start);
        if (!v->is_object()) {
            throw TypeError("json: '" + std::string(dotted.substr(0, start == 0 ? 0 : start - 1)) +
                            "' is a " + type_name(v->type()) + ", not an object (looking up '" +
                            std::string(dotted) + "')");
        }
        v = v->find(key);
        if (!v) {
            throw TypeError("json: missing key '" + std::string(key) + "' (looking up '" +
                            std::string(dotted) + "')");
        }
        if (dot == std::string_view::npos) return *v;
        start = dot + 1;
    }
}

const Value& Value::at(std::size_t i) const {
    const Array& a = as_array();
    if (i >= a.size()) {
        throw TypeError("json: index " + std::to_string(i) + " out of range (size " +
                        std::to_string(a.size()) + ")");
    }
    return a[i];
}

void Value::push_back(Value v) {
    if (is_null()) v_ = Array{};
    as_array().push_back(std::move(v));
}

std::size_t Value::size() const {
    if (const auto* a = std::get_if<Array>(&v_)) return a->size();
    if (const auto* o = std::get_if<Object>(&v_)) return o->size();
    return 0;
}

bool operator==(const Value& a, const Value& b) {
    // Numbers compare by value whatever their storage (1 == 1.0), as JSON has one number type.
    if (a.is_number() && b.is_number()) {
        if (a.is_integer() && b.is_integer()) return a.as_int() == b.as_int();
        return a.as_number() == b.as_number();
    }
    if (a.type() != b.type()) return false;
    switch (a.type()) {
        case Type::null:
            return true;
        case Type::boolean:
            return a.as_bool() == b.as_bool();
        case Type::string:
            return a.as_string() == b.as_string();
        case Type::array:
            return a.as_array() == b.as_array();
        case Type::object:
            return a.as_object() == b.as_object();
        case Type::number:
            break;
    }
    return false;
}

// ---- writer --------------------------------------------------------------------------------

std::string format_number(double x) {
    if (!std::isfinite(x)) return "null";
    char buf[64];
    // Shortest representation that round-trips (C++17 to_chars without a precision).
    const auto r = std::to_chars(buf, buf + sizeof buf, x);
    return std::string(buf, r.ptr);
}

namespace {

// Length of the valid UTF-8 sequence starting at s[i] (a byte >= 0x80), or 0 if it is not
// valid RFC 3629 UTF-8 (overlong forms, surrogates, code points above U+10FFFF, truncation).
std::size_t utf8_sequence_length(std::string_view s, std::size_t i) {
    const auto b0 = static_cast<unsigned char>(s[i]);
    std::size_t len = 0;
    unsigned cp = 0;
    if (b0 >= 0xC2 && b0 <= 0xDF) {
        len = 2;
        cp = b0 & 0x1Fu;
    } else if (b0 >= 0xE0 && b0 <= 0xEF) {
        len = 3;
        cp = b0 & 0x0Fu;
    } else if (b0 >= 0xF0 && b0 <= 0xF4) {
        len = 4;
        cp = b0 & 0x07u;
    } else {
        return 0;
    }
    if (i + len > s.size()) return 0;
    for (std::size_t k = 1; k < len; ++k) {
        const auto b = static_cast<unsigned char>(s[i + k]);
        if ((b & 0xC0u) != 0x80u) return 0;
        cp = (cp << 6) | (b & 0x3Fu);
    }
    const unsigned min_cp = len == 2 ? 0x80u : len == 3 ? 0x800u : 0x10000u;
    if (cp < min_cp || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
    return len;
}

// Escapes quotes, backslashes and control characters; valid UTF-8 passes through unchanged and
// any invalid byte becomes U+FFFD, so the output is always valid JSON that parse() accepts.
void write_string(std::string& out, const std::string& s) {
    static const char* const kHex = "0123456789abcdef";
    out += '"';
    for (std::size_t i = 0; i < s.size();) {
        const auto c = static_cast<unsigned char>(s[i]);
        if (c >= 0x80) {
            const std::size_t len = utf8_sequence_length(s, i);
            if (len == 0) {
                out += "\\ufffd";
                ++i;
            } else {
                out.append(s, i, len);
                i += len;
            }
            continue;
        }
        switch (c) {
            case '"':
                out += "\\\"";
                break;
            case '\\':
                out += "\\\\";
                break;
            case '\b':
                out += "\\b";
                break;
            case '\f':
                out += "\\f";
                break;
            case '\n':
                out += "\\n";
                break;
            case '\r':
                out += "\\r";
                break;
            case '\t':
                out += "\\t";
                break;
            default:
                if (c < 0x20) {
                    out += "\\u00";
                    out += kHex[c >> 4];
                    out += kHex[c & 0xF];
                } else {
                    out += static_cast<char>(c);
                }
        }
        ++i;
    }
    out += '"';
}

bool is_scalar(const Value& v) {
    return !v.is_array() && !v.is_object();
}

void write_value(std::string& out, const Value& v, int indent, int level) {
    const auto newline = [&](int lv) {
        out += '\n';
        out.append(static_cast<std::size_t>(indent * lv), ' ');
    };
    switch (v.type()) {
        case Type::null:
            out += "null";
            return;
        case Type::boolean:
            out += v.as_bool() ? "true" : "false";
            return;
        case Type::number:
            out += v.is_integer() ? std::to_string(v.as_int()) : format_number(v.as_number());
            return;
        case Type::string:
            write_string(out, v.as_string());
            return;
        case Type::array: {
            const Array& a = v.as_array();
            if (a.empty()) {
                out += "[]";
                return;
            }
            // Arrays of scalars (profiles, spectra) on one line keep the file readable.
            bool flat = indent == 0;
            if (!flat) {
                flat = true;
                for (const auto& e : a) flat = flat && is_scalar(e);
            }
            out += '[';
            for (std::size_t i = 0; i < a.size(); ++i) {
                if (i) out += flat && indent > 0 ? ", " : ",";
                if (!flat) newline(level + 1);
                write_value(out, a[i], indent, level + 1);
            }
            if (!flat) newline(level);
            out += ']';
            return;
        }
        case Type::object: {
            const Object& o = v.as_object();
            if (o.empty()) {
                out += "{}";
                return;
            }
            out += '{';
            for (std::size_t i = 0; i < o.size(); ++i) {
                if (i) out += ',';
                if (indent > 0) newline(level + 1);
                write_string(out, o[i].first);
                out += indent > 0 ? ": " : ":";
                write_value(out, o[i].second, indent, level + 1);
            }
            if (indent > 0) newline(level);
            out += '}';
            return;
        }
    }
}

}  // namespace

std::string dump(const Value& v, int indent) {
    std::string out;
    write_value(out, v, indent < 0 ? 0 : indent, 0);
    return out;
}

// ---- parser --------------------------------------------------------------------------------

namespace {

class Parser {
  public:
    explicit Parser(std::string_view text) : s_(text) {}

    Value parse_document() {
        skip_ws();
        Value v = parse_value(0);
        skip_ws();
        if (pos_ != s_.size()) fail("unexpected characters after the JSON value");
        return v;
    }

  private:
    [[noreturn]] void fail(const std::string& what) const { fail_at(what, pos_); }

    [[noreturn]] void fail_at(const std::string& what, std::size_t at) const {
        std::size_t line = 1, col = 1;
        for (std::size_t i = 0; i < at && i < s_.size(); ++i) {
            if (s_[i] == '\n') {
                ++line;
                col = 1;
            } else {
                ++col;
            }
        }
        throw ParseError("json: " + what + " at line " + std::to_string(line) + ", column " +
                             std::to_string(col) + " (offset " + std::to_string(at) + ")",
                         at, line, col);
    }

    bool at_end() const { return pos_ >= s_.size(); }
    char peek() const { return at_end() ? '\0' : s_[pos_]; }

    void skip_ws() {
        while (!at_end()) {
            const char c = s_[pos_];
            if (c != ' ' && c != '\t' && c != '\n' && c != '\r') break;
            ++pos_;
        }
    }

    void expect_literal(std::string_view lit) {
        if (s_.substr(pos_, lit.size()) != lit)
            fail("invalid literal (expected '" + std::string(lit) + "')");
        pos_ += lit.size();
    }

    Value parse_value(int depth) {
        if (depth >= kMaxDepth) fail("nesting deeper than " + std::to_string(kMaxDepth));
        if (at_end()) fail("unexpected end of input (expected a value)");
        switch (peek()) {
            case '{':
                return parse_object(depth);
            case '[':
                return parse_array(depth);
            case '"':
                return Value(parse_string());
            case 't':
                expect_literal("true");
                return Value(true);
            case 'f':
                expect_literal("false");
                return Value(false);
            case 'n':
                expect_literal("null");
                return Value();
            default:
                if (peek() == '-' || (peek() >= '0' && peek() <= '9')) return parse_number();
                fail(std::string("unexpected character '") + printable(peek()) + "'");
        }
    }

    static std::string printable(char c) {
        const auto u = static_cast<unsigned char>(c);
        if (u >= 0x20 && u < 0x7F) return std::string(1, c);
        static const char* const kHex = "0123456789abcdef";
        return std::string("\\x") + kHex[u >> 4] + kHex[u & 0xF];
    }

    Value parse_object(int depth) {
        ++pos_;  // '{'
        Object o;
        std::unordered_set<std::string> keys;
        skip_ws();
        if (peek() == '}') {
            ++pos_;
            return Value(std::move(o));
        }
        for (;;) {
            skip_ws();
            if (peek() != '"') fail("expected a string key");
            const std::size_t key_at = pos_;
            std::string key = parse_string();
            if (!keys.insert(key).second) fail_at("duplicate key '" + key + "'", key_at);
            skip_ws();
            if (peek() != ':') fail("expected ':' after an object key");
            ++pos_;
            skip_ws();
            Value v = parse_value(depth + 1);
            o.emplace_back(std::move(key), std::move(v));
            skip_ws();
            if (peek() == ',') {
                ++pos_;
                continue;
            }
            if (peek() == '}') {
                ++pos_;
                return Value(std::move(o));
            }
            fail(at_end() ? "unterminated object" : "expected ',' or '}' in an object");
        }
    }

    Value parse_array(int depth) {
        ++pos_;  // '['
        Array a;
        skip_ws();
        if (peek() == ']') {
            ++pos_;
            return Value(std::move(a));
        }
        for (;;) {
            skip_ws();
            a.push_back(parse_value(depth + 1));
            skip_ws();
            if (peek() == ',') {
                ++pos_;
                continue;
            }
            if (peek() == ']') {
                ++pos_;
                return Value(std::move(a));
            }
            fail(at_end() ? "unterminated array" : "expected ',' or ']' in an array");
        }
    }

    Value parse_number() {
        const std::size_t start = pos_;
        const auto digit = [&] { return !at_end() && peek() >= '0' && peek() <= '9'; };
        bool integral = true;
        if (peek() == '-') ++pos_;
        if (!digit()) fail("expected a digit in a number");
        if (peek() == '0') {
            ++pos_;
            if (digit()) fail_at("leading zero in a number", start);
        } else {
            while (digit()) ++pos_;
        }
        if (peek() == '.') {
            integral = false;
            ++pos_;
            if (!digit()) fail("expected a digit after the decimal point");
            while (digit()) ++pos_;
        }
        if (peek() == 'e' || peek() == 'E') {
            integral = false;
            ++pos_;
            if (peek() == '+' || peek() == '-') ++pos_;
            if (!digit()) fail("expected a digit in the exponent");
            while (digit()) ++pos_;
        }
        const char* first = s_.data() + start;
        const char* last = s_.data() + pos_;
        // "-0" is the writer's form of -0.0: keep the sign (an int64 cannot).
        if (integral && !(last - first == 2 && first[0] == '-' && first[1] == '0')) {
            std::int64_t i = 0;
            const auto r = std::from_chars(first, last, i);
            if (r.ec == std::errc() && r.ptr == last) return Value(i);
            // Too large for int64: fall through to double (JSON allows it).
        }
        double x = 0.0;
        const auto r = std::from_chars(first, last, x);
        if (r.ec == std::errc::result_out_of_range) {
            // from_chars leaves x unset here; strtod tells overflow (inf, no JSON meaning:
            // refused) from underflow (to zero or a subnormal, harmless: accepted).
            const std::string token(first, last);
            const double y = std::strtod(token.c_str(), nullptr);
            if (!std::isfinite(y) || std::fabs(y) > 1.0) fail_at("number out of range", start);
            return Value(y);
        }
        if (r.ec != std::errc() || r.ptr != last) fail_at("invalid number", start);
        return Value(x);
    }

    unsigned hex4() {
        if (pos_ + 4 > s_.size()) fail("truncated \\u escape");
        unsigned u = 0;
        for (int k = 0; k < 4; ++k) {
            const char c = s_[pos_++];
            u <<= 4;
            if (c >= '0' && c <= '9')
                u |= static_cast<unsigned>(c - '0');
            else if (c >= 'a' && c <= 'f')
                u |= static_cast<unsigned>(c - 'a' + 10);
            else if (c >= 'A' && c <= 'F')
                u |= static_cast<unsigned>(c - 'A' + 10);
            else
                fail_at("invalid hex digit in \\u escape", pos_ - 1);
        }
        return u;
    }

    static void append_utf8(std::string& out, unsigned cp) {
        if (cp < 0x80) {
            out += static_cast<char>(cp);
        } else if (cp < 0x800) {
            out += static_cast<char>(0xC0 | (cp >> 6));
            out += static_cast<char>(0x80 | (cp & 0x3F));
        } else if (cp < 0x10000) {
            out += static_cast<char>(0xE0 | (cp >> 12));
            out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (cp & 0x3F));
        } else {
            out += static_cast<char>(0xF0 | (cp >> 18));
            out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
            out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (cp & 0x3F));
        }
    }

    void copy_utf8(std::string& out) {
        const std::size_t len = utf8_sequence_length(s_, pos_);
        if (len == 0) fail("invalid UTF-8 in a string");
        out.append(s_.substr(pos_, len));
        pos_ += len;
    }

    std::string parse_string() {
        ++pos_;  // opening quote
        std::string out;
        for (;;) {
            if (at_end()) fail("unterminated string");
            const auto c = static_cast<unsigned char>(s_[pos_]);
            if (c == '"') {
                ++pos_;
                return out;
            }
            if (c < 0x20) fail("unescaped control character in a string");
            if (c >= 0x80) {
                copy_utf8(out);
                continue;
            }
            if (c != '\\') {
                out += static_cast<char>(c);
                ++pos_;
                continue;
            }
            ++pos_;
            if (at_end()) fail("unterminated escape");
            const char e = s_[pos_++];
            switch (e) {
                case '"':
                    out += '"';
                    break;
                case '\\':
                    out += '\\';
                    break;
                case '/':
                    out += '/';
                    break;
                case 'b':
                    out += '\b';
                    break;
                case 'f':
                    out += '\f';
                    break;
                case 'n':
                    out += '\n';
                    break;
                case 'r':
                    out += '\r';
                    break;
                case 't':
                    out += '\t';
                    break;
                case 'u': {
                    const std::size_t esc_at = pos_ - 2;
                    unsigned cp = hex4();
                    if (cp >= 0xDC00 && cp <= 0xDFFF) fail_at("lone low surrogate", esc_at);
                    if (cp >= 0xD800 && cp <= 0xDBFF) {
                        // A high surrogate must be followed by an escaped low surrogate.
                        if (s_.substr(pos_, 2) != "\\u") fail_at("lone high surrogate", esc_at);
                        pos_ += 2;
                        const unsigned lo = hex4();
                        if (lo < 0xDC00 || lo > 0xDFFF) fail_at("lone high surrogate", esc_at);
                        cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
                    }
                    append_utf8(out, cp);
                    break;
                }
                default:
                    fail_at(std::string("invalid escape '\\") + printable(e) + "'", pos_ - 2);
            }
        }
    }

    std::string_view s_;
    std::size_t pos_ = 0;
};

}  // namespace

Value parse(std::string_view text) {
    return Parser(text).parse_document();
}

Value parse_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("json: cannot open '" + path + "' for reading");
    std::ostringstream ss;
    ss << in.rdbuf();
    try {
        return parse(ss.str());
    } catch (const ParseError& e) {
        throw ParseError(path + ": " + e.what(), e.offset(), e.line(), e.column());
    }
}

void write_file(const std::string& path, const Value& v, int indent) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("json: cannot open '" + path + "' for writing");
    out << dump(v, indent) << '\n';
    out.flush();
    if (!out) throw std::runtime_error("json: write to '" + path + "' failed");
}

}  // namespace bedwave::json
