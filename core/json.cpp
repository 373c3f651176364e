#include "core/json.hpp"

#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <vector>

namespace bedwave::json {

namespace {

// Where the parser is: one frame per open object or array, for the duplicate-key check and
// for messages ("dem.wave", "points[3]").
struct Frame {
    bool object = false;
    std::set<std::string, std::less<>> keys;  // keys seen so far (objects)
    std::string key;                          // the current member (objects)
    long index = -1;                          // the current element (arrays)
};

std::string path_of(const std::vector<Frame>& stack) {
    std::string p;
    for (const Frame& f : stack) {
        if (!f.object) {
            p += "[" + std::to_string(f.index) + "]";
        } else if (!f.key.empty()) {
            p += (p.empty() ? "" : ".") + f.key;
        }
    }
    return p.empty() ? "the top level" : "'" + p + "'";
}

}  // namespace

Value parse(std::string_view text) {
    using Event = Value::parse_event_t;
    std::vector<Frame> stack;
    const Value::parser_callback_t check = [&](int, Event ev, Value& parsed) {
        switch (ev) {
            case Event::object_start:
            case Event::array_start:
                if (!stack.empty() && !stack.back().object) ++stack.back().index;
                if (stack.size() >= static_cast<std::size_t>(kMaxDepth)) {
                    throw ParseError("json: nesting deeper than " + std::to_string(kMaxDepth) +
                                     " levels at " + path_of(stack));
                }
                stack.push_back(Frame{ev == Event::object_start, {}, {}, -1});
                break;
            case Event::key: {
                Frame& f = stack.back();
                const auto& k = parsed.get_ref<const std::string&>();
                f.key.clear();
                if (!f.keys.insert(k).second) {
                    throw ParseError("json: duplicate key '" + k + "' in the object at " +
                                     path_of(stack));
                }
                f.key = k;
                break;
            }
            case Event::value:
                if (!stack.empty() && !stack.back().object) ++stack.back().index;
                break;
            case Event::object_end:
            case Event::array_end:
                stack.pop_back();
                break;
        }
        return true;
    };
    try {
        return Value::parse(text.begin(), text.end(), check);
    } catch (const Value::parse_error& e) {
        // "[json.exception.parse_error.101] parse error at line 1, column 7: ..." -> drop the id.
        std::string what = e.what();
        if (const auto close = what.find("] "); what.rfind('[', 0) == 0 && close != what.npos)
            what.erase(0, close + 2);
        throw ParseError("json: " + what + " (byte " + std::to_string(e.byte) + ")");
    }
}

Value parse_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("json: cannot open '" + path + "' for reading");
    std::ostringstream ss;
    ss << in.rdbuf();
    try {
        return parse(ss.str());
    } catch (const ParseError& e) {
        throw ParseError(path + ": " + e.what());
    }
}

std::string dump(const Value& v, int indent) {
    return v.dump(indent > 0 ? indent : -1, ' ', false, Value::error_handler_t::replace);
}

void write_file(const std::string& path, const Value& v) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("json: cannot open '" + path + "' for writing");
    out << dump(v) << '\n';
    out.flush();
    if (!out) throw std::runtime_error("json: write to '" + path + "' failed");
}

const Value* find(const Value& v, std::string_view key) {
    if (!v.is_object()) return nullptr;
    const auto it = v.find(key);
    return it == v.end() ? nullptr : &*it;
}

const Value* find_path(const Value& v, std::string_view dotted) {
    const Value* cur = &v;
    for (std::size_t start = 0;;) {
        const std::size_t dot = dotted.find('.', start);
        cur = find(*cur, dotted.substr(start, dot == dotted.npos ? dotted.npos : dot - start));
        if (!cur || dot == dotted.npos) return cur;
        start = dot + 1;
    }
}

const Value& at_path(const Value& v, std::string_view dotted) {
    const Value* cur = &v;
    for (std::size_t start = 0;;) {
        const std::size_t dot = dotted.find('.', start);
        const std::string_view key =
            dotted.substr(start, dot == dotted.npos ? dotted.npos : dot - start);
        if (!cur->is_object()) {
            throw std::out_of_range(
                "json: '" + std::string(dotted.substr(0, start ? start - 1 : 0)) + "' is " +
                cur->type_name() + ", not an object (looking up '" + std::string(dotted) + "')");
        }
        cur = find(*cur, key);
        if (!cur) {
            throw std::out_of_range("json: missing member '" + std::string(key) +
                                    "' (looking up '" + std::string(dotted) + "')");
        }
        if (dot == dotted.npos) return *cur;
        start = dot + 1;
    }
}

double number_or_nan(const Value& v) {
    return v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>();
}

double number_at(const Value& v, std::string_view key) {
    const Value* m = find(v, key);
    return m && (m->is_number() || m->is_null()) ? number_or_nan(*m)
                                                 : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace bedwave::json
