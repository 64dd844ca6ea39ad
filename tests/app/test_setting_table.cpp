// io/setting_table.h: the scene file's [render] numbers and the command
// line's are one table, so both take the same values and refuse the same.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "base/error.h"
#include "io/scene_loader.h"
#include "io/setting_table.h"
#include "options.h"

using namespace rt;

namespace {

// What --help would show and the table's value after parse_options and
// apply_options of `flag value` over the default scene.
struct Applied {
    bool refused = false;
    std::string message;
    SceneSettings settings;
};
Applied on_the_command_line(const char* flag, const std::string& value) {
    Applied a;
    // --noise with a progressive sampler, which it needs (a budget refuses an explicit one).
    std::vector<const char*> argv = {"raytracer", flag, value.c_str()};
    if (std::string(flag) == "--noise") argv.insert(argv.end(), {"--sampler", "sobol"});
    try {
        const app::Options o = app::parse_options(int(argv.size()), argv.data());
        SceneFile file = parse_scene("", "empty.toml");
        app::apply_options(o, file);
        a.settings = file.render;
    } catch (const InputError& e) {
        a.refused = true;
        a.message = e.what();
    }
    return a;
}

Applied in_the_file(const char* key, const std::string& value) {
    Applied a;
    try {
        a.settings =
            parse_scene("[render]\nsampler = \"sobol\"\n" + std::string(key) + " = " + value + "\n", "t.toml").render;
    } catch (const InputError& e) {
        a.refused = true;
        a.message = e.what();
    }
    return a;
}

}  // namespace

TEST(SettingTable, FileAndCommandLineTakeTheSameRange) {
    int both = 0;
    for (const IntegerSetting& row : integer_settings()) {
        // The row's maximum is taken and the value below its minimum refused, by name.
        auto expect_range = [&](const Applied& at_max, const Applied& under) {
            EXPECT_FALSE(at_max.refused) << at_max.message;
            EXPECT_EQ(row.get(at_max.settings), row.max);
            EXPECT_TRUE(under.refused);
            EXPECT_NE(under.message.find("must be in " + range_text(row)), std::string::npos) << under.message;
        };
        const std::string max = std::to_string(row.max), below = std::to_string(row.min - 1);
        if (row.key) {
            SCOPED_TRACE(row.key);
            expect_range(in_the_file(row.key, max), in_the_file(row.key, below));
        }
        if (row.flag) {
            SCOPED_TRACE(row.flag);
            expect_range(on_the_command_line(row.flag, max), on_the_command_line(row.flag, below));
        }
        both += row.key && row.flag;
    }
    for (const RealSetting& row : real_settings()) {
        const std::string above = std::to_string(double(row.max) * 2.0), below = "-1";
        if (row.key) {
            SCOPED_TRACE(row.key);
            EXPECT_TRUE(in_the_file(row.key, above).refused);
            const Applied under = in_the_file(row.key, below);
            EXPECT_TRUE(under.refused);
            EXPECT_NE(under.message.find("must be in " + range_text(row)), std::string::npos) << under.message;
            EXPECT_EQ(row.get(in_the_file(row.key, "0.5").settings), 0.5f);
        }
        if (row.flag) {
            SCOPED_TRACE(row.flag);
            for (const std::string& bad : {above, below, std::string("nan")}) {
                const Applied a = on_the_command_line(row.flag, bad);
                EXPECT_TRUE(a.refused) << bad;
                EXPECT_NE(a.message.find("must be a number in " + range_text(row)), std::string::npos) << a.message;
            }
            const Applied half = on_the_command_line(row.flag, "0.5");
            EXPECT_FALSE(half.refused) << half.message;
            EXPECT_EQ(row.get(half.settings), half.refused ? -1.0f : 0.5f);
        }
        both += row.key && row.flag;
    }
    EXPECT_EQ(both, 11) << "the rows the file and the command line share";
}

// Adaptive sampling's need for a progressive sampler is one rule, said by
// each side in its own words.
TEST(SettingTable, OneRuleForAdaptiveSampling) {
    SceneSettings s;
    s.noise = 0.02f;
    s.sampler = SamplerKind::Cmj;
    EXPECT_NE(settings_conflict(s).find("needs a progressive sampler"), std::string::npos);
    s.sampler = SamplerKind::Sobol;
    EXPECT_EQ(settings_conflict(s), "");
    try {
        parse_scene("[render]\nnoise = 0.02\n", "t.toml");
        ADD_FAILURE() << "noise with cmj was taken";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("t.toml:2:9: error: 'noise' in [render]: adaptive sampling needs a "
                                             "progressive sampler"),
                  std::string::npos)
            << e.what();
    }
    const std::vector<const char*> argv = {"raytracer", "--noise", "0.02"};
    SceneFile file = parse_scene("", "empty.toml");
    try {
        app::apply_options(app::parse_options(int(argv.size()), argv.data()), file);
        ADD_FAILURE() << "--noise with cmj was taken";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("--noise: adaptive sampling needs a progressive sampler"),
                  std::string::npos)
            << e.what();
    }
}
