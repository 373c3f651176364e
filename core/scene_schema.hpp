// The scene schema: one table per section, one row per key (core/scene_schema.cpp). A row holds
// the key, where its value lives in Scene (a pointer to member), its bounds or allowed names
// (names of models taken from their registries), its one-line meaning and, where the key is
// special, its hooks. The default is the struct's (core/scene.hpp). One table drives the
// reader with its range checks and messages, the writer of the effective scene (both in
// core/scene_toml.cpp) and docs/scenes.md (`bedwave scene-docs`, core/scene_docs.cpp).
//
// To add a key: add the field with its default to its struct in scene.hpp and one row to its
// section in scene_schema.cpp; then regenerate docs/scenes.md (`bedwave scene-docs >
// docs/scenes.md`; test Scene.DocsAreGeneratedFromTheSchema fails until you do).
#pragma once

#include <array>
#include <functional>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include "core/scene.hpp"

namespace bedwave::schema {

// Where a key's value lives: a reference into the Scene.
template <class T>
using Access = std::function<T&(Scene&)>;
using Member = std::variant<Access<double>, Access<int>, Access<long long>,
                            Access<unsigned long long>, Access<bool>, Access<std::string>,
                            Access<std::vector<std::string>>, Access<std::array<double, 3>>>;

// section.*member: the Access of a pointer to member of a section struct.
template <class C, class T>
Access<T> at(C Scene::*section, T C::*member) {
    return [section, member](Scene& s) -> T& { return (s.*section).*member; };
}

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr long long kNoMax = std::numeric_limits<long long>::max();

// Bounds of a number (ends open or closed) or of an integer (lo, hi inclusive); the lower
// bound of each entry of a 3-vector.
struct Bounds {
    double lo = -kInf, hi = kInf;
    bool lo_open = false, hi_open = false;
    long long int_lo = 0, int_hi = kNoMax;
};
inline Bounds closed(double lo, double hi) {
    return {lo, hi, false, false};
}
inline Bounds open(double lo, double hi) {
    return {lo, hi, true, true};
}
inline Bounds open_closed(double lo, double hi) {
    return {lo, hi, true, false};
}  // (lo, hi]
inline Bounds closed_open(double lo, double hi) {
    return {lo, hi, false, true};
}  // [lo, hi)
inline Bounds integers(long long lo, long long hi = kNoMax) {
    Bounds b;
    b.int_lo = lo;
    b.int_hi = hi;
    return b;
}
inline Bounds at_least(double lo) {
    return {lo, kInf, false, false};
}

using Names = std::function<std::vector<std::string>()>;

struct Key {
    std::string key;
    Member member;
    Bounds bounds;
    Names names;               // allowed words of a string or a list of strings (none: any)
    bool allow_empty = false;  // lists: [] allowed
    std::string meaning;

    // ---- hooks for the keys that are not plain values ----
    // The value may also be this word (t_spinup = "auto"): word_flag is set when it is given
    // (false otherwise), and a set flag is written back as the word.
    std::string word;
    Access<bool> word_flag;
    // Set to whether the key is in the scene (a default that derive() may adjust, or not).
    Access<bool> given;
    // A default that follows other keys (read before this one): applied when the key is
    // absent. default_doc says it in docs/scenes.md.
    std::function<void(Scene&)> default_follows;
    std::string default_doc;
    // Written with this value (scene.version), accepted and ignored when read.
    std::function<std::string()> written_as;
    // A range that depends on other keys: `also` says it in docs/scenes.md and `cross_check`
    // (if any) refuses a scene outside it, once the whole scene is read and derived
    // (check_consistency(), core/scene.cpp, runs every row's check in table order).
    std::string also;
    std::function<void(const Scene&)> cross_check;

    Key or_word(std::string w, Access<bool> flag) && {
        word = std::move(w);
        word_flag = std::move(flag);
        return std::move(*this);
    }
    Key given_flag(Access<bool> flag) && {
        given = std::move(flag);
        return std::move(*this);
    }
    Key default_from(std::function<void(Scene&)> f, std::string doc) && {
        default_follows = std::move(f);
        default_doc = std::move(doc);
        return std::move(*this);
    }
    Key constrained(std::string text, std::function<void(const Scene&)> check = {}) && {
        also = std::move(text);
        cross_check = std::move(check);
        return std::move(*this);
    }
    Key empty_allowed() && {
        allow_empty = true;
        return std::move(*this);
    }
};

// Row builders, one per kind of value.
Key number(std::string key, Access<double> m, Bounds b, std::string meaning);
Key integer(std::string key, Access<int> m, Bounds b, std::string meaning);
Key integer(std::string key, Access<unsigned long long> m, Bounds b, std::string meaning);
Key flag(std::string key, Access<bool> m, std::string meaning);
Key word(std::string key, Access<std::string> m, Names allowed, std::string meaning);
Key text(std::string key, Access<std::string> m, std::string meaning);  // any string
Key words(std::string key, Access<std::vector<std::string>> m, Names allowed,
          std::string meaning);  // a list of allowed words, no repeats
Key vector3(std::string key, Access<std::array<double, 3>> m, double lo, std::string meaning);
Key computed(std::string key, Member m, std::string meaning);  // [derived]: written only

struct Section {
    std::string name;
    std::vector<Key> keys;
    // Run after every key of the section is read (and before unknown keys are refused): what
    // ties keys of the section together (canonical stage order, t_average = "auto").
    std::function<void(Scene&)> after_read;
    std::string intro;  // docs/scenes.md: prose after the heading
};

// The sections a scene file may have, in file order (scene, particles, ..., report).
const std::vector<Section>& scene_schema();
// The [derived] values written after them (computed by derive(), never read).
const Section& derived_schema();

// docs/scenes.md, generated from the tables.
std::string scene_docs_markdown();

}  // namespace bedwave::schema
