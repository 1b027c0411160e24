// The --headless command script is parsed and checked before anything runs.
#include <gtest/gtest.h>

#include "Script.h"

namespace obscura::native {
namespace {

TEST(Script, ParsesCommandsSkippingCommentsAndBlankLines) {
    auto commands = parseScript(
        "# a comment\n"
        "open demo:phantom:32\n"
        "\n"
        "viewport 128 96   # trailing comment\n"
        "camera 30 20 90\n"
        "method phong shininess=32\n"
        "wait_final\n"
        "save out.png\n");
    ASSERT_TRUE(commands.ok()) << commands.error();
    ASSERT_EQ(commands->size(), 6u);
    EXPECT_EQ((*commands)[0].verb, "open");
    EXPECT_EQ((*commands)[0].args, std::vector<std::string>{"demo:phantom:32"});
    EXPECT_EQ((*commands)[1].line, 4);
    EXPECT_EQ((*commands)[1].args, (std::vector<std::string>{"128", "96"}));
    EXPECT_EQ((*commands)[3].args, (std::vector<std::string>{"phong", "shininess=32"}));
}

TEST(Script, RefusesUnknownCommandsNamingTheLine) {
    auto commands = parseScript("open x\nfly 10\n");
    ASSERT_FALSE(commands.ok());
    EXPECT_NE(commands.error().find("line 2"), std::string::npos);
    EXPECT_NE(commands.error().find("fly"), std::string::npos);
}

TEST(Script, RefusesWrongArgumentsWithUsage) {
    auto missing = parseScript("viewport 128\n");
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().find("usage: viewport WIDTH HEIGHT"), std::string::npos);
    auto word = parseScript("orbit left 10\n");
    ASSERT_FALSE(word.ok());
    EXPECT_NE(word.error().find("'left' is not a number"), std::string::npos);
    EXPECT_FALSE(parseScript("camera 30 20\n").ok());
    EXPECT_FALSE(parseScript("camera home 3\n").ok());
    EXPECT_TRUE(parseScript("camera home\ncamera 1 2 3 0 0 0\n").ok());
    EXPECT_FALSE(parseScript("quality png\n").ok());
    EXPECT_FALSE(parseScript("method phong =3\n").ok());
}

}  // namespace
}  // namespace obscura::native
