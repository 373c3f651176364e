// What core/json.hpp adds to nlohmann::ordered_json: the strict parse (duplicate keys, depth
// limit, messages naming where), exact integers and doubles, NaN -> null, key order, at_path.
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
    v["dem"]["particles"] = 1651;
    v["dem"]["steps"] = std::int64_t{123456789012};
    v["dem"]["dt"] = 7.192722130995228e-05;
    v["dem"]["wave"]["present"] = true;
    v["dem"]["wave"]["speed"] = -0.36;
    v["dem"]["wave"]["mode_spectrum"] = std::vector<double>{1.0, 0.9, 1e-300, 5e-324};
    v["tfm"]["stability"]["k_critical"] = nullptr;
    return v;
}

std::string parse_error(const std::string& text) {
    try {
        json::parse(text);
    } catch (const json::ParseError& e) {
        return e.what();
    }
    return "(accepted)";
}

}  // namespace

TEST(Json, RoundTripPrettyAndCompact) {
    const json::Value v = summary_like();
    for (int indent : {0, 2}) {
        const std::string text = json::dump(v, indent);
        EXPECT_EQ(json::parse(text), v) << text;
        EXPECT_EQ(json::dump(json::parse(text), indent), text);  // writing is deterministic
    }
    EXPECT_EQ(json::dump(v, 0).find('\n'), std::string::npos);  // compact is one line
}

TEST(Json, KeepsInsertionOrder) {
    json::Value v;
    v["zeta"] = 1;
    v["alpha"] = 2;
    v["mid"] = 3;
    EXPECT_EQ(json::dump(json::parse(json::dump(v)), 0), R"({"zeta":1,"alpha":2,"mid":3})");
}

TEST(Json, DoublesRoundTripBitExactly) {
    std::mt19937_64 rng(42);
    std::uniform_int_distribution<std::uint64_t> bits;
    int tested = 0;
    while (tested < 20000) {
        const std::uint64_t b = bits(rng);
        double x = 0.0;
        std::memcpy(&x, &b, sizeof x);
        if (!std::isfinite(x)) continue;
        ++tested;
        const std::string text = json::dump(json::Value(x));
        ASSERT_TRUE(same_bits(x, json::parse(text).get<double>())) << text;
    }
    for (double x : {0.1, 1.0 / 3.0, -0.0, 5e-324, 2.2250738585072014e-308,
                     std::numeric_limits<double>::max(), 9007199254740993.0, 1e22, 6.0}) {
        const json::Value back = json::parse(json::dump(json::Value(x)));
        EXPECT_TRUE(back.is_number_float()) << x;  // 6.0 stays a double ("6.0")
        EXPECT_TRUE(same_bits(x, back.get<double>())) << x;
    }
    EXPECT_EQ(json::dump(json::Value(0.1)), "0.1");
}

TEST(Json, IntegersStayExact) {
    const std::int64_t big = 9007199254740993;  // 2^53 + 1: not a double
    const json::Value back = json::parse(json::dump(json::Value(big)));
    EXPECT_TRUE(back.is_number_integer());
    EXPECT_EQ(back.get<std::int64_t>(), big);
    EXPECT_EQ(json::parse("-9223372036854775808").get<std::int64_t>(), INT64_MIN);
    const json::Value counts = json::parse(json::dump(summary_like()));
    EXPECT_TRUE(counts.at("dem").at("particles").is_number_integer());
    EXPECT_EQ(counts.at("dem").at("steps").get<std::int64_t>(), 123456789012);
}

TEST(Json, NonFiniteWrittenAsNull) {
    json::Value v;
    v["nan"] = std::numeric_limits<double>::quiet_NaN();
    v["inf"] = std::numeric_limits<double>::infinity();
    v["ninf"] = -std::numeric_limits<double>::infinity();
    v["arr"] = std::vector<double>{1.5, std::nan("")};
    const std::string text = json::dump(v, 0);
    EXPECT_EQ(text, R"({"nan":null,"inf":null,"ninf":null,"arr":[1.5,null]})");
    const json::Value back = json::parse(text);
    EXPECT_TRUE(std::isnan(json::number_or_nan(back.at("nan"))));
    EXPECT_TRUE(std::isnan(json::number_or_nan(back.at("arr").at(1))));
    EXPECT_EQ(json::number_or_nan(back.at("arr").at(0)), 1.5);
}

TEST(Json, InvalidUtf8IsWrittenAsReplacementCharacter) {
    const std::string bad = "caf\xe9";
    const std::string written = json::dump(json::Value(bad));
    EXPECT_EQ(json::parse(written).get<std::string>(), "caf\xef\xbf\xbd");
}

TEST(Json, DuplicateKeysRefusedWithThePath) {
    EXPECT_NE(parse_error(R"({"a": 1, "a": 2})").find("duplicate key 'a'"), std::string::npos);
    const std::string nested = parse_error(R"({"dem": {"wave": [{}, {"x": 1, "x": 2}]}})");
    EXPECT_NE(nested.find("duplicate key 'x'"), std::string::npos) << nested;
    EXPECT_NE(nested.find("dem.wave[1]"), std::string::npos) << nested;
    // The same key in different objects is fine.
    EXPECT_NO_THROW(json::parse(R"({"a": {"a": 1}, "b": [{"a": 1}, {"a": 2}]})"));
}

TEST(Json, DepthLimit) {
    const int n = json::kMaxDepth;
    EXPECT_NO_THROW(json::parse(std::string(n, '[') + std::string(n, ']')));
    const std::string msg = parse_error(std::string(n + 1, '[') + std::string(n + 1, ']'));
    EXPECT_NE(msg.find("nesting deeper than 256"), std::string::npos) << msg;
    EXPECT_NE(parse_error(std::string(100000, '[')), "(accepted)");
}

TEST(Json, StrictSyntaxErrorsNameThePosition) {
    for (const char* bad :
         {"", "{\"a\": 1,}", "[1, 2,]", "01", "NaN", "[1, // c\n2]", "{} x", "\"\xc3\""}) {
        const std::string msg = parse_error(bad);
        EXPECT_NE(msg.find("line"), std::string::npos) << bad << " -> " << msg;
        EXPECT_NE(msg.find("byte"), std::string::npos) << bad << " -> " << msg;
    }
    EXPECT_NE(parse_error("{\"a\": }").find("line 1, column 7"), std::string::npos)
        << parse_error("{\"a\": }");
}

TEST(Json, AtPathNamesTheMissingMember) {
    const json::Value v = summary_like();
    EXPECT_EQ(json::at_path(v, "dem.particles").get<int>(), 1651);
    EXPECT_EQ(json::at_path(v, "dem.wave.speed").get<double>(), -0.36);
    EXPECT_TRUE(json::at_path(v, "tfm.stability.k_critical").is_null());
    EXPECT_EQ(json::find_path(v, "dem.wave.amplitude"), nullptr);
    EXPECT_EQ(json::find(v, "missing"), nullptr);
    EXPECT_EQ(json::find(v.at("scene"), "x"), nullptr);  // not an object
    try {
        json::at_path(v, "dem.wave.amplitude");
        ADD_FAILURE() << "missing key accepted";
    } catch (const std::out_of_range& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("'amplitude'"), std::string::npos) << msg;
        EXPECT_NE(msg.find("dem.wave.amplitude"), std::string::npos) << msg;
    }
    try {
        json::at_path(v, "dem.dt.x");
        ADD_FAILURE() << "lookup through a number accepted";
    } catch (const std::out_of_range& e) {
        EXPECT_NE(std::string(e.what()).find("'dem.dt' is number"), std::string::npos) << e.what();
    }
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
    }
    std::filesystem::remove_all(dir);
}
