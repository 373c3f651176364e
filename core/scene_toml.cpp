// The scene schema against TOML (see scene_toml.hpp). Each key is read once, range-checked,
// and marked as consumed; whatever is left over in a section is an unknown key. All messages
// name the key, the value and the allowed range.
#include "core/scene_toml.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <type_traits>

#include "core/errors.hpp"
#include "core/format.hpp"
#include "core/scene_schema.hpp"

namespace bedwave::scene_toml {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

std::string join(const std::vector<std::string>& v, const std::string& sep) {
    std::string s;
    for (const auto& x : v) {
        if (!s.empty()) s += sep;
        s += x;
    }
    return s;
}

std::string range_text(double lo, double hi, bool lo_open, bool hi_open) {
    return std::string(lo_open ? "(" : "[") + shortest(lo) + ", " +
           (hi == kInf ? std::string("inf") : shortest(hi)) + (hi_open || hi == kInf ? ")" : "]");
}

// Text of a node for messages: the TOML form of the value, with its type for non-scalars.
std::string show(const toml::node& n) {
    std::ostringstream o;
    if (auto s = n.as_string()) {
        o << '"' << s->get() << '"';
    } else if (auto f = n.as_floating_point()) {
        o << shortest(f->get());
    } else if (auto a = n.as_array()) {
        o << '[';
        for (std::size_t i = 0; i < a->size(); ++i) o << (i ? ", " : "") << show(*a->get(i));
        o << ']';
    } else if (n.is_table()) {
        o << "a table";
    } else {
        n.visit([&](auto&& x) { o << x; });
    }
    return o.str();
}

std::string type_name(const toml::node& n) {
    switch (n.type()) {
        case toml::node_type::string:
            return "a string";
        case toml::node_type::integer:
            return "an integer";
        case toml::node_type::floating_point:
            return "a float";
        case toml::node_type::boolean:
            return "a boolean";
        case toml::node_type::array:
            return "an array";
        case toml::node_type::table:
            return "a table";
        default:
            return "a date/time";
    }
}

const toml::table* section(const toml::table& root, const std::string& name) {
    const toml::node* n = root.get(name);
    if (!n) return nullptr;
    if (!n->is_table()) {
        throw InputError(name, show(*n) + " (" + type_name(*n) + ")", "a table [" + name + "]");
    }
    return n->as_table();
}

namespace {

// A TOML number as a double. Integers too large for an exact double are converted (rounded)
// rather than refused by toml++'s value<double>(), so the range check names them.
double as_double(const toml::node& n) {
    if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
    return n.value<double>().value();
}

// Reads the keys of one section, remembering which were used.
class SectionReader {
  public:
    SectionReader(const toml::table* tbl, std::string section)
        : tbl_(tbl), section_(std::move(section)) {}

    // Number in a range. lo/hi inclusive unless the *_open flags say otherwise.
    void number(const std::string& key, double& out, double lo, double hi, bool lo_open = false,
                bool hi_open = false) {
        const toml::node* n = take(key);
        if (!n) return;
        if (!n->is_number()) wrong_type(key, *n, "a number");
        const double v = as_double(*n);
        check_range(key, v, lo, hi, lo_open, hi_open);
        out = v;
    }
    void integer(const std::string& key, long long& out, long long lo, long long hi) {
        const toml::node* n = take(key);
        if (!n) return;
        if (!n->is_integer()) wrong_type(key, *n, "an integer");
        const long long v = n->value<long long>().value();
        if (v < lo || v > hi) {
            throw InputError(
                full(key), std::to_string(v),
                "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
        }
        out = v;
    }
    void integer(const std::string& key, int& out, int lo, int hi) {
        long long v = out;
        integer(key, v, lo, hi);
        out = static_cast<int>(v);
    }
    void boolean(const std::string& key, bool& out) {
        const toml::node* n = take(key);
        if (!n) return;
        if (!n->is_boolean()) wrong_type(key, *n, "true or false");
        out = n->value<bool>().value();
    }
    // A string, one of `allowed` unless that is empty.
    void string(const std::string& key, std::string& out,
                const std::vector<std::string>& allowed = {}) {
        const toml::node* n = take(key);
        if (!n) return;
        if (!n->is_string()) wrong_type(key, *n, allowed.empty() ? "a string" : one_of(allowed));
        const std::string v = n->value<std::string>().value();
        if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
            throw InputError(full(key), '"' + v + '"', one_of(allowed));
        }
        out = v;
    }
    // A list of strings, each one of `allowed`, no repeats.
    void string_list(const std::string& key, std::vector<std::string>& out,
                     const std::vector<std::string>& allowed, bool allow_empty) {
        const toml::node* n = take(key);
        if (!n) return;
        const std::string want = "a list of " + one_of(allowed);
        const toml::array* a = n->as_array();
        if (!a) wrong_type(key, *n, want);
        std::vector<std::string> v;
        for (const auto& e : *a) {
            if (!e.is_string()) throw InputError(full(key), show(*n), want);
            const std::string s = e.value<std::string>().value();
            if (std::find(allowed.begin(), allowed.end(), s) == allowed.end()) {
                throw InputError(full(key), '"' + s + '"', want);
            }
            if (std::find(v.begin(), v.end(), s) != v.end()) {
                throw InputError(full(key), show(*n), want + " without repeats");
            }
            v.push_back(s);
        }
        if (v.empty() && !allow_empty) throw InputError(full(key), "[]", "a non-empty " + want);
        out = v;
    }
    void number3(const std::string& key, std::array<double, 3>& out, double lo) {
        const toml::node* n = take(key);
        if (!n) return;
        const std::string want = "an array of 3 numbers, each >= " + shortest(lo);
        const toml::array* a = n->as_array();
        if (!a || a->size() != 3) throw InputError(full(key), show(*n), want);
        for (std::size_t i = 0; i < 3; ++i) {
            const toml::node* e = a->get(i);
            if (!e || !e->is_number()) throw InputError(full(key), show(*n), want);
            const double v = as_double(*e);
            if (!(v >= lo) || !std::isfinite(v)) throw InputError(full(key), show(*n), want);
            out[i] = v;
        }
    }
    // A number, or the string `word` (e.g. "auto"; returns true for the word).
    bool number_or_word(const std::string& key, double& out, const std::string& word, double lo,
                        double hi, bool lo_open = false, bool hi_open = false) {
        const toml::node* n = take(key);
        if (!n) return false;
        if (n->is_string()) {
            if (n->value<std::string>().value() == word) return true;
            throw InputError(
                full(key), show(*n),
                "a number in " + range_text(lo, hi, lo_open, hi_open) + " or \"" + word + "\"");
        }
        if (!n->is_number()) wrong_type(key, *n, "a number or \"" + word + "\"");
        const double v = as_double(*n);
        check_range(key, v, lo, hi, lo_open, hi_open);
        out = v;
        return false;
    }
    // An integer in [lo, hi] or the string `word` (returns true for the word).
    bool integer_or_word(const std::string& key, int& out, const std::string& word, int lo,
                         int hi) {
        const toml::node* n = tbl_ ? tbl_->get(key) : nullptr;
        if (n && n->is_string()) {
            take(key);
            if (n->value<std::string>().value() == word) return true;
            throw InputError(full(key), show(*n),
                             "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                 "] or \"" + word + "\"");
        }
        integer(key, out, lo, hi);
        return false;
    }
    bool has(const std::string& key) const { return tbl_ && tbl_->get(key); }

    // Every key of the section must have been read.
    void finish(const std::vector<std::string>& known_hint = {}) const {
        if (!tbl_) return;
        for (auto&& [k, v] : *tbl_) {
            const std::string key(k.str());
            if (!used_.count(key)) {
                std::vector<std::string> known(used_all_.begin(), used_all_.end());
                known.insert(known.end(), known_hint.begin(), known_hint.end());
                throw InputError(full(key), show(v),
                                 "no such key in [" + section_ + "]; known keys: " + join(known));
            }
        }
    }

  private:
    const toml::node* take(const std::string& key) {
        used_all_.insert(key);
        if (!tbl_) return nullptr;
        const toml::node* n = tbl_->get(key);
        if (n) used_.insert(key);
        return n;
    }
    std::string full(const std::string& key) const { return section_ + "." + key; }
    static std::string one_of(const std::vector<std::string>& allowed) {
        std::vector<std::string> q;
        for (const auto& a : allowed) q.push_back('"' + a + '"');
        return "one of " + join(q);
    }
    [[noreturn]] void wrong_type(const std::string& key, const toml::node& n,
                                 const std::string& want) const {
        throw InputError(full(key), show(n) + " (" + type_name(n) + ")", want);
    }
    void check_range(const std::string& key, double v, double lo, double hi, bool lo_open,
                     bool hi_open) const {
        const bool ok =
            std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
        if (!ok) throw InputError(full(key), shortest(v), range_text(lo, hi, lo_open, hi_open));
    }

    const toml::table* tbl_;
    std::string section_;
    std::set<std::string> used_, used_all_;
};

// One key of the schema: read into s through its member, with its hooks.
void read_key(SectionReader& r, const schema::Key& k, Scene& s) {
    const bool present = r.has(k.key);
    if (k.given) k.given(s) = present;
    if (k.default_follows && !present) k.default_follows(s);
    const schema::Bounds& b = k.bounds;
    const auto names = [&] { return k.names ? k.names() : std::vector<std::string>{}; };
    std::visit(
        [&](const auto& access) {
            auto& out = access(s);
            using T = std::decay_t<decltype(out)>;
            if constexpr (std::is_same_v<T, double>) {
                if (k.word.empty()) {
                    r.number(k.key, out, b.lo, b.hi, b.lo_open, b.hi_open);
                } else {
                    k.word_flag(s) =
                        r.number_or_word(k.key, out, k.word, b.lo, b.hi, b.lo_open, b.hi_open);
                }
            } else if constexpr (std::is_same_v<T, int>) {
                const int lo = static_cast<int>(b.int_lo), hi = static_cast<int>(b.int_hi);
                if (k.word.empty()) {
                    r.integer(k.key, out, lo, hi);
                } else {
                    k.word_flag(s) = r.integer_or_word(k.key, out, k.word, lo, hi);
                }
            } else if constexpr (std::is_same_v<T, unsigned long long> ||
                                 std::is_same_v<T, long long>) {
                long long v = static_cast<long long>(out);
                r.integer(k.key, v, b.int_lo, b.int_hi);
                out = static_cast<T>(v);
            } else if constexpr (std::is_same_v<T, bool>) {
                r.boolean(k.key, out);
            } else if constexpr (std::is_same_v<T, std::string>) {
                r.string(k.key, out, names());
            } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
                r.string_list(k.key, out, names(), k.allow_empty);
            } else {
                static_assert(std::is_same_v<T, std::array<double, 3>>);
                r.number3(k.key, out, b.lo);
            }
        },
        k.member);
}

// One key of the schema as a TOML value.
void insert_key(toml::table& t, const schema::Key& k, const Scene& s) {
    if (k.written_as) {
        t.insert(k.key, k.written_as());
        return;
    }
    Scene& m = const_cast<Scene&>(s);  // the accessors give references; nothing is changed
    if (!k.word.empty() && k.word_flag(m)) {
        t.insert(k.key, k.word);
        return;
    }
    std::visit(
        [&](const auto& access) {
            const auto& v = access(m);
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, std::vector<std::string>>) {
                toml::array a;
                for (const auto& x : v) a.push_back(x);
                t.insert(k.key, std::move(a));
            } else if constexpr (std::is_same_v<T, std::array<double, 3>>) {
                t.insert(k.key, toml::array{v[0], v[1], v[2]});
            } else if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
                t.insert(k.key, static_cast<std::int64_t>(v));
            } else {
                t.insert(k.key, v);
            }
        },
        k.member);
}

}  // namespace

std::string value_text(const schema::Key& k, const Scene& s) {
    toml::table t;
    insert_key(t, k, s);
    return toml_text(*t.get(k.key));
}

namespace {

toml::table section_table(const schema::Section& sec, const Scene& s) {
    toml::table t;
    for (const auto& k : sec.keys) insert_key(t, k, s);
    return t;
}

}  // namespace

void read_sections(const toml::table& root, Scene& s) {
    for (const auto& sec : schema::scene_schema()) {
        SectionReader r(section(root, sec.name), sec.name);
        for (const auto& k : sec.keys) read_key(r, k, s);
        if (sec.after_read) sec.after_read(s);
        r.finish();
    }
}

toml::table sections_table(const Scene& s) {
    toml::table t;
    for (const auto& sec : schema::scene_schema()) t.insert(sec.name, section_table(sec, s));
    return t;
}

toml::table derived_table(const Scene& s) {
    const auto& sec = schema::derived_schema();
    return toml::table{{sec.name, section_table(sec, s)}};
}

// One TOML value as text. Strings (and string arrays) go through toml++'s formatter, which owns
// the escaping. Floats are written in their shortest round-trip form (toml++ as packaged by
// Debian prints 17 significant digits, 0.1 as 0.10000000000000001, which nobody wants to read
// in a scene file), always with a '.', 'e', "inf" or "nan" so they read back as floats.
std::string toml_text(const toml::node& n) {
    if (const auto* f = n.as_floating_point()) {
        std::string t = shortest(f->get());
        if (t.find_first_of(".eEn") == std::string::npos) t += ".0";
        return t;
    }
    if (const auto* a = n.as_array()) {
        std::string t = "[";
        for (std::size_t i = 0; i < a->size(); ++i) t += (i ? ", " : "") + toml_text(*a->get(i));
        return t + "]";
    }
    std::ostringstream o;
    o << toml::toml_formatter{
        n, toml::toml_formatter::default_flags & ~toml::format_flags::allow_literal_strings};
    return o.str();
}

void write_sections(std::ostream& o, const toml::table& root,
                    const std::vector<std::string>& order) {
    for (const auto& name : order) {
        const toml::table* t = root.get_as<toml::table>(name);
        if (!t) continue;
        o << "[" << name << "]\n";
        for (auto&& [k, v] : *t) o << k.str() << " = " << toml_text(v) << "\n";
        o << "\n";
    }
}

}  // namespace bedwave::scene_toml
