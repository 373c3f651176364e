// JSON value, writer and strict parser (core/json.hpp): round trips and parser errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <string>

#include <unistd.h>

#include "core/json.hpp"

namespace json = bedwave::json;

namespace {

// Bitwise equality: round trips of doubles must be exact, including -0.0 and subnormals.
bool same_bits(double a, double b) {
    std::uint64_t x = 0, y = 0;
    std::memcpy(&x, &a, sizeof x);
    std::memcpy(&y, &b, sizeof y);
    return x == y;
}

json::Value summary_like() {
    json::Value v;
    v["scene"] = "paper_fig4";
    v["version"] = "0.1.0+abc";
    json::Value& dem = v["dem"];
    dem["particles"] = 1651;
    dem["steps"] = std::int64_t{123456789012};
    dem["dt"] = 7.192722130995228e-05;
    dem["wave"]["present"] = true;
    dem["wave"]["speed"] = -0.36;
    dem["wave"]["mode_spectrum"] = json::Value::from({1.0, 0.9, 1e-300, 5e-324});
    dem["wave"]["nothing"] = nullptr;
    v["tfm"]["stability"]["k_critical"] = json::Value();
    v["list_of_objects"].push_back(json::Object{{"a", 1}, {"b", json::Array{}}});
    v["list_of_objects"].push_back(json::Value::object());
    v["text"] = "quote \" backslash \\ tab \t newline \n bell \x07 e-acute \xc3\xa9";
    return v;
}

}  // namespace

TEST(Json, NestedRoundTripPrettyAndCompact) {
    const json::Value v = summary_like();
    for (int indent : {0, 2, 4}) {
        const std::string text = json::dump(v, indent);
        const json::Value back = json::parse(text);
        EXPECT_EQ(back, v) << text;
        EXPECT_EQ(json::dump(back, indent), text);  // writing is deterministic
    }
}

TEST(Json, KeepsInsertionOrder) {
    json::Value v;
    v["zeta"] = 1;
    v["alpha"] = 2;
    v["mid"] = 3;
    const json::Value back = json::parse(json::dump(v));
    ASSERT_EQ(back.size(), 3u);
    EXPECT_EQ(back.as_object()[0].first, "zeta");
    EXPECT_EQ(back.as_object()[1].first, "alpha");
    EXPECT_EQ(back.as_object()[2].first, "mid");
}

TEST(Json, PrettyFormatIsTwoSpaceIndent) {
    json::Value v;
    v["a"] = 1;
    v["b"]["c"] = json::Value::from({1.5, 2.0});
    v["d"] = json::Array{};
    EXPECT_EQ(json::dump(v),
              "{\n  \"a\": 1,\n  \"b\": {\n    \"c\": [1.5, 2]\n  },\n  \"d\": []\n}");
    EXPECT_EQ(json::dump(v, 0), R"({"a":1,"b":{"c":[1.5,2]},"d":[]})");
}

TEST(Json, DoublesRoundTripExactly) {
    std::mt19937_64 rng(42);
    std::uniform_int_distribution<std::uint64_t> bits;
    int tested = 0;
    while (tested < 20000) {
        const std::uint64_t b = bits(rng);
        double x = 0.0;
        std::memcpy(&x, &b, sizeof x);
        if (!std::isfinite(x)) continue;
        ++tested;
        const double y = json::parse(json::format_number(x)).as_number();
        ASSERT_TRUE(same_bits(x, y)) << json::format_number(x);
    }
    for (double x : {0.1, 1.0 / 3.0, -0.0, 5e-324, 2.2250738585072014e-308,
                     std::numeric_limits<double>::max(), 9007199254740993.0, 1e22, 123456789.0}) {
        EXPECT_TRUE(same_bits(x, json::parse(json::format_number(x)).as_number()))
            << json::format_number(x);
    }
    EXPECT_EQ(json::format_number(0.1), "0.1");  // shortest form, not 0.10000000000000001
}

TEST(Json, IntegersStayExact) {
    const std::int64_t big = 9007199254740993;  // 2^53 + 1: not a double
    json::Value v = big;
    EXPECT_EQ(json::parse(json::dump(v)).as_int(), big);
    EXPECT_EQ(json::parse("-9223372036854775808").as_int(), INT64_MIN);
    // Beyond int64: still a valid JSON number, read as double.
    EXPECT_DOUBLE_EQ(json::parse("18446744073709551616").as_number(), 18446744073709551616.0);
    EXPECT_EQ(json::parse("3.0").as_int(), 3);
    EXPECT_THROW(json::parse("3.5").as_int(), json::TypeError);
}

TEST(Json, NonFiniteWrittenAsNull) {
    json::Value v;
    v["nan"] = std::numeric_limits<double>::quiet_NaN();
    v["inf"] = std::numeric_limits<double>::infinity();
    v["ninf"] = -std::numeric_limits<double>::infinity();
    v["arr"] = json::Value::from({1.0, std::nan("")});
    const std::string text = json::dump(v, 0);
    EXPECT_EQ(text, R"({"nan":null,"inf":null,"ninf":null,"arr":[1,null]})");
    const json::Value back = json::parse(text);
    EXPECT_TRUE(back.at("nan").is_null());
    EXPECT_TRUE(std::isnan(back.at("arr").at(1).as_number_or_nan()));
}

TEST(Json, UnicodeEscapes) {
    EXPECT_EQ(json::parse(R"("\u00e9")").as_string(), "\xc3\xa9");
    EXPECT_EQ(json::parse(R"("\u20AC")").as_string(), "\xe2\x82\xac");
    EXPECT_EQ(json::parse(R"("\ud83d\ude00")").as_string(), "\xf0\x9f\x98\x80");  // U+1F600
    EXPECT_EQ(json::parse(R"("\u0000")").as_string(), std::string(1, '\0'));
    EXPECT_EQ(json::parse(R"("a\/b\b\f\n\r\t")").as_string(), "a/b\b\f\n\r\t");
    // Raw UTF-8 passes through; control characters are escaped by the writer and read back.
    const std::string s = std::string("x\x01y\x1f") + "\xe2\x82\xac";
    EXPECT_EQ(json::dump(json::Value(s)), "\"x\\u0001y\\u001f\xe2\x82\xac\"");
    EXPECT_EQ(json::parse(json::dump(json::Value(s))).as_string(), s);
    // Invalid UTF-8 from a caller (a Latin-1 byte, a truncated sequence, an encoded surrogate)
    // is written as U+FFFD, so the writer never produces a file the strict parser refuses.
    const std::string bad = "caf\xe9 \xe2\x82 \xed\xa0\x80!";
    const std::string written = json::dump(json::Value(bad));
    EXPECT_EQ(written, "\"caf\\ufffd \\ufffd\\ufffd \\ufffd\\ufffd\\ufffd!\"");
    EXPECT_EQ(json::parse(written).as_string(),
              "caf\xef\xbf\xbd \xef\xbf\xbd\xef\xbf\xbd \xef\xbf\xbd\xef\xbf\xbd\xef\xbf\xbd!");
    // Keys are strings too.
    json::Value obj;
    obj[bad] = 1;
    EXPECT_NO_THROW(json::parse(json::dump(obj)));
}

TEST(Json, DottedPathLookup) {
    const json::Value v = json::parse(json::dump(summary_like()));
    EXPECT_EQ(v.at_path("dem.particles").as_int(), 1651);
    EXPECT_EQ(v.at_path("dem.wave.speed").as_number(), -0.36);
    EXPECT_EQ(v.at_path("scene").as_string(), "paper_fig4");
    EXPECT_TRUE(v.at_path("tfm.stability.k_critical").is_null());
    try {
        v.at_path("dem.wave.amplitude");
        ADD_FAILURE() << "missing key accepted";
    } catch (const json::TypeError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("'amplitude'"), std::string::npos) << msg;
        EXPECT_NE(msg.find("dem.wave.amplitude"), std::string::npos) << msg;
    }
    try {
        v.at_path("dem.dt.x");
        ADD_FAILURE() << "lookup through a number accepted";
    } catch (const json::TypeError& e) {
        EXPECT_NE(std::string(e.what()).find("'dem.dt' is a number"), std::string::npos)
            << e.what();
    }
}

TEST(Json, AccessErrors) {
    const json::Value v = json::parse(R"({"a": [1, 2], "s": "x"})");
    EXPECT_THROW(v.at("missing"), json::TypeError);
    EXPECT_THROW(v.at("a").at(2), json::TypeError);
    EXPECT_THROW(v.at("s").as_number(), json::TypeError);
    EXPECT_EQ(v.find("missing"), nullptr);
    EXPECT_TRUE(v.contains("a"));
    try {
        v.at("missing");
    } catch (const json::TypeError& e) {
        EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos);
    }
}

// Each bad document must be refused with a ParseError at the stated (line, column).
struct BadCase {
    const char* text;
    std::size_t line, column;
    const char* message_part;
};

TEST(Json, ParserErrorsHavePositions) {
    const BadCase cases[] = {
        {"", 1, 1, "unexpected end"},
        {"{\"a\": 1,}", 1, 9, "expected a string key"},  // trailing comma
        {"[1, 2,]", 1, 7, "unexpected character"},
        {"{\"a\" 1}", 1, 6, "expected ':'"},
        {"[1 2]", 1, 4, "expected ',' or ']'"},
        {"01", 1, 1, "leading zero"},
        {"1.", 1, 3, "digit after the decimal point"},
        {"-", 1, 2, "expected a digit"},
        {"1e", 1, 3, "exponent"},
        {"1e400", 1, 1, "out of range"},
        {"NaN", 1, 1, "unexpected character"},
        {"nul", 1, 1, "invalid literal"},
        {"\"abc", 1, 5, "unterminated string"},
        {"\"a\tb\"", 1, 3, "control character"},
        {"\"\\x\"", 1, 2, "invalid escape"},
        {"\"\\u12g4\"", 1, 6, "invalid hex digit"},
        {"\"\\ud83d\"", 1, 2, "lone high surrogate"},
        {"\"\\ude00\"", 1, 2, "lone low surrogate"},
        {"\"\xc3\"", 1, 2, "UTF-8"},
        {"\"\xc0\xaf\"", 1, 2, "UTF-8"},      // overlong '/'
        {"\"\xed\xa0\x80\"", 1, 2, "UTF-8"},  // encoded surrogate
        {"{\"a\": 1, \"a\": 2}", 1, 10, "duplicate key 'a'"},
        {"{}\n  x", 2, 3, "after the JSON value"},
        {"[1,\n2,\n// c\n3]", 3, 1, "unexpected character"},  // no comments
        {"[\n", 2, 1, "unexpected end"},
        {"{\"a\":1", 1, 7, "unterminated object"},
    };
    for (const auto& c : cases) {
        try {
            json::parse(c.text);
            ADD_FAILURE() << "accepted: " << c.text;
        } catch (const json::ParseError& e) {
            EXPECT_EQ(e.line(), c.line) << c.text << " -> " << e.what();
            EXPECT_EQ(e.column(), c.column) << c.text << " -> " << e.what();
            EXPECT_NE(std::string(e.what()).find(c.message_part), std::string::npos)
                << c.text << " -> " << e.what();
        }
    }
}

TEST(Json, DepthLimit) {
    const std::string ok =
        std::string(json::kMaxDepth - 1, '[') + std::string(json::kMaxDepth - 1, ']');
    EXPECT_NO_THROW(json::parse(ok));
    const std::string deep(100000, '[');  // would overflow the stack without the limit
    EXPECT_THROW(json::parse(deep), json::ParseError);
}

TEST(Json, FileRoundTripAndErrorsNameThePath) {
    // Unique per process: several build trees may run the suite at once on one machine.
    const auto dir = std::filesystem::temp_directory_path() /
                     ("bedwave_core_json_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const std::string path = (dir / "summary.json").string();
    const json::Value v = summary_like();
    json::write_file(path, v);
    EXPECT_EQ(json::parse_file(path), v);
    EXPECT_THROW(json::parse_file((dir / "missing.json").string()), std::runtime_error);
    EXPECT_THROW(json::write_file((dir / "no_dir" / "x.json").string(), v), std::runtime_error);
    {
        std::FILE* f = std::fopen(path.c_str(), "w");
        ASSERT_NE(f, nullptr);
        std::fputs("{\"a\": }", f);
        std::fclose(f);
    }
    try {
        json::parse_file(path);
        ADD_FAILURE() << "accepted a broken file";
    } catch (const json::ParseError& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        EXPECT_EQ(e.column(), 7u);
    }
    std::filesystem::remove_all(dir);
}
