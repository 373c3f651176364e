// The scene schema (core/scene_schema.hpp) against TOML: the one reader of every section, with
// its range checks and messages, and the writer of the effective scene. Private to core (toml++
// is core's private dependency).
#pragma once

#include <ostream>
#include <string>
#include <vector>

#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

#include "core/scene.hpp"
#include "core/scene_schema.hpp"

namespace bedwave::scene_toml {

// Text of a node for messages: the TOML form of the value, with its type for non-scalars.
std::string show(const toml::node& n);
std::string type_name(const toml::node& n);  // "a string", "an integer", ...
// The table `name` of root (nullptr if absent); InputError if it is not a table.
const toml::table* section(const toml::table& root, const std::string& name);

// Reads every section of the schema from root into s: each key read once, range-checked
// (InputError naming the key, the value and the allowed range), absent keys left at their
// defaults, any other key in a section refused.
void read_sections(const toml::table& root, Scene& s);

// Every key of the schema's sections with its value in s, and the [derived] table.
toml::table sections_table(const Scene& s);
toml::table derived_table(const Scene& s);

// The strings of v with sep between them.
std::string join(const std::vector<std::string>& v, const std::string& sep = ", ");
// "(lo, hi]" and the like, as in the range messages; an infinite upper end is "inf)".
std::string range_text(double lo, double hi, bool lo_open, bool hi_open);
// The value of one key in s as the effective scene writes it.
std::string value_text(const schema::Key& k, const Scene& s);

// One value as written in a scene file (floats in their shortest round-trip form).
std::string toml_text(const toml::node& n);
// The tables of root named in `order`, each as [name] with its keys sorted.
void write_sections(std::ostream& o, const toml::table& root,
                    const std::vector<std::string>& order);

}  // namespace bedwave::scene_toml
