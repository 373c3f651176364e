// The lines a finished run prints (pipeline/headline.hpp), from a hand-made summary.json: values
// with their standard errors rounded to the error, the loud lines for lower-bound errors and a
// non-stationary window, and nothing for a directory without a summary.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "pipeline/headline.hpp"

namespace fs = std::filesystem;

TEST(Headline, ValuesWithErrorsAndWarnings) {
    const fs::path d = fs::path(::testing::TempDir()) / "bedwave_headline";
    fs::remove_all(d);
    fs::create_directories(d);
    EXPECT_EQ(bedwave::pipeline::headline(d), "");
    std::ofstream(d / "summary.json") << R"({"dem": {
        "realizations": 2,
        "wave": {"present": true, "waves_in_box": 1, "wavelength": 6.0, "speed": 0.39,
                 "amplitude": 0.39, "phi_plateau": 0.618},
        "estimates": {"speed": {"value": 0.39213, "sem": 0.00262},
                      "amplitude": {"value": 0.39107, "sem": 0.00148},
                      "phi_plateau": {"value": 0.61821, "sem": 0.00134}},
        "errors": {"blocks": 54, "block_time": 5.5, "tau_int_time": 0.43, "lower_bound": true},
        "stationarity": {"stationary": false}}})";
    const std::string h = bedwave::pipeline::headline(d);
    EXPECT_NE(h.find("wave present   yes (1 wave in the box, wavelength 6)"), std::string::npos)
        << h;
    EXPECT_NE(h.find("speed          0.3921 ± 0.0026"), std::string::npos) << h;
    EXPECT_NE(h.find("amplitude      0.3911 ± 0.0015"), std::string::npos) << h;
    EXPECT_NE(h.find("plateau phi    0.6182 ± 0.0013"), std::string::npos) << h;
    EXPECT_NE(h.find("54 blocks of 5.5 time units, 2 realizations"), std::string::npos) << h;
    EXPECT_NE(h.find("lower bounds"), std::string::npos) << h;
    EXPECT_NE(h.find("not stationary"), std::string::npos) << h;
}

// Realizations that disagree beyond their errors (dem.realization_consistency) get a loud line
// that names the number, its chi2 and the Birge ratio; agreeing ones get none.
TEST(Headline, RealizationsThatDisagreeAreSaidLoudly) {
    const fs::path d = fs::path(::testing::TempDir()) / "bedwave_headline_consistency";
    fs::remove_all(d);
    fs::create_directories(d);
    auto write = [&](bool speed_ok) {
        std::ofstream(d / "summary.json") << R"({"dem": {"realizations": 2,
            "estimates": {"speed": {"value": 0.56, "sem": 0.0005, "sem_scaled": 0.0018}},
            "realization_consistency": {"threshold_p": 0.001, "consistent": )"
                                          << (speed_ok ? "true" : "false") << R"(, "numbers": {
              "speed": {"chi2": 12.9, "dof": 1, "p_value": 3.3e-4, "birge_ratio": 3.59,
                        "consistent": )" << (speed_ok ? "true" : "false")
                                          << R"(},
              "amplitude": {"chi2": 0.4, "dof": 1, "p_value": 0.53, "birge_ratio": 0.63,
                            "consistent": true}}}}})";
    };
    write(false);
    std::string h = bedwave::pipeline::headline(d);
    EXPECT_NE(h.find("WARNING: the realizations disagree beyond their standard errors on speed "
                     "(chi2 12.9, 1 dof, Birge ratio 3.6)"),
              std::string::npos)
        << h;
    EXPECT_EQ(h.find("amplitude ("), std::string::npos) << h;
    write(true);
    h = bedwave::pipeline::headline(d);
    EXPECT_EQ(h.find("disagree"), std::string::npos) << h;
}

// No wave (a homogenized bed): the dominant mode is the noise's and is said so, not as "2
// waves in the box".
TEST(Headline, NoWaveSaysTheModeIsTheNoises) {
    const fs::path d = fs::path(::testing::TempDir()) / "bedwave_headline_nowave";
    fs::remove_all(d);
    fs::create_directories(d);
    std::ofstream(d / "summary.json") << R"({"dem": {
        "wave": {"present": false, "waves_in_box": 2, "wavelength": 9.0},
        "estimates": {"amplitude": {"value": 0.0083, "sem": 0.0006}}}})";
    const std::string h = bedwave::pipeline::headline(d);
    EXPECT_NE(h.find("wave present   no (the noise's dominant mode: 2 in the box, wavelength 9)"),
              std::string::npos)
        << h;
    EXPECT_EQ(h.find("waves in the box"), std::string::npos) << h;
    fs::remove_all(d);
}

// A pattern that did not travel (the amps set's 10 x 10 x 6 box at phi_avg 0.54): a bed at rest,
// said on the first line and in a WARNING, not as a wave with a tiny speed.
TEST(Headline, ABedAtRestIsNotCalledAWave) {
    const fs::path d = fs::path(::testing::TempDir()) / "bedwave_headline_at_rest";
    fs::remove_all(d);
    fs::create_directories(d);
    auto write = [&](bool travelling) {
        std::ofstream(d / "summary.json")
            << R"({"dem": {"wave": {"present": true, "waves_in_box": 2, "wavelength": 3.0,
                 "travelling": )"
            << (travelling ? "true" : "false") << R"(, "travelled_wavelengths": 0.0015,
                 "travelled_wavelengths_sem": 0.0005, "travel_duration": 999.7},
            "estimates": {"speed": {"value": 4.6e-6, "sem": 1.6e-6},
                          "box_temperature": {"value": 8.7e-9, "sem": 3.6e-9}}}})";
    };
    write(false);
    std::string h = bedwave::pipeline::headline(d);
    EXPECT_NE(h.find("wave present   at rest (2 waves in the box, wavelength 3)"),
              std::string::npos)
        << h;
    EXPECT_NE(h.find("WARNING: no travelling wave: the bed is at rest, a frozen pattern (it moved "
                     "0.0015 ± 0.0005 of a wavelength in 999.7 time units (speed "
                     "0.0000046 ± 0.0000016), box T 8.7e-09 ± 4e-09"),
              std::string::npos)
        << h;
    // The same numbers with the key true (or absent, a summary written before it): a wave.
    write(true);
    h = bedwave::pipeline::headline(d);
    EXPECT_NE(h.find("wave present   yes"), std::string::npos) << h;
    EXPECT_EQ(h.find("at rest"), std::string::npos) << h;
    fs::remove_all(d);
}
