#include "server/http/access.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "server/http/query.hpp"
#include "shared/core/error.hpp"
#include "shared/core/random_token.hpp"

namespace fs = std::filesystem;
using namespace leadtime::server;

namespace {

class TokenFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("leadtime-access-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path file() const { return dir_ / "sub" / "experimenter.token"; }
  void write(const std::string& text) const {
    fs::create_directories(file().parent_path());
    std::ofstream(file()) << text;
  }
  fs::path dir_;
};

TEST(Tokens, AreSixtyFourHexDigitsAndDiffer) {
  std::set<std::string> seen;
  for (int i = 0; i < 100; ++i) {
    const std::string t = leadtime::make_token();
    ASSERT_EQ(t.size(), 64u);
    EXPECT_EQ(t.find_first_not_of("0123456789abcdef"), std::string::npos) << t;
    seen.insert(t);
  }
  EXPECT_EQ(seen.size(), 100u);
}

TEST(Tokens, AJoinTokenFlagTakesWhatATokenMayHold) {
  EXPECT_EQ(leadtime::join_token_problem(leadtime::make_token()), "");
  EXPECT_EQ(leadtime::join_token_problem("Study_3-xyz"), "");
  for (const char* bad : {"", "a b", "tok/en", "t\xc3\xa9", "token\n"})
    EXPECT_EQ(leadtime::join_token_problem(bad), "a join token has only letters, digits, '_' and '-'") << bad;
}

TEST(Tokens, CompareWholeAndNeverEmpty) {
  EXPECT_TRUE(same_token("abc", "abc"));
  EXPECT_FALSE(same_token("abc", "abd"));
  EXPECT_FALSE(same_token("abc", "abcd"));
  EXPECT_FALSE(same_token("", ""));
}

TEST(Tokens, BearerHeaderIsParsed) {
  EXPECT_EQ(bearer_token("Bearer abc").value_or("-"), "abc");
  EXPECT_EQ(bearer_token("bearer  abc ").value_or("-"), "abc");
  EXPECT_FALSE(bearer_token("Basic abc").has_value());
  EXPECT_FALSE(bearer_token("Bearer ").has_value());
  EXPECT_FALSE(bearer_token("").has_value());
}

TEST(Tokens, QueryValuesAreFoundByName) {
  EXPECT_EQ(Query::of_target("/ws/sessions/3?token=T1").value("token").value_or("-"), "T1");
  EXPECT_EQ(Query::of_target("/ws/sessions/3?observe=1&token=T2").value("token").value_or("-"), "T2");
  EXPECT_EQ(Query::of_target("/ws/sessions/3?observe=1&token=T2").value("observe").value_or("-"), "1");
  EXPECT_FALSE(Query::of_target("/ws/sessions/3?tokens=T").value("token").has_value());
  EXPECT_FALSE(Query::of_target("/ws/sessions/3").value("token").has_value());
}

TEST_F(TokenFile, IsMadeOnceWithOwnerOnlyModeAndKept) {
  bool created = false;
  const std::string first = load_or_create_token(file(), created);
  EXPECT_TRUE(created);
  EXPECT_EQ(first.size(), 64u);
  struct stat st {};
  ASSERT_EQ(::stat(file().c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  const std::string again = load_or_create_token(file(), created);
  EXPECT_FALSE(created);
  EXPECT_EQ(again, first);
}

TEST_F(TokenFile, AnExperimenterChosenTokenIsRead) {
  write("my-own_token-0123456789abcdefghijklmn\n");
  bool created = true;
  EXPECT_EQ(load_or_create_token(file(), created), "my-own_token-0123456789abcdefghijklmn");
  EXPECT_FALSE(created);
}

TEST_F(TokenFile, ABadTokenIsRefusedNamingTheFile) {
  bool created = false;
  write("short\n");
  try {
    (void)load_or_create_token(file(), created);
    FAIL() << "a 5-character token was taken";
  } catch (const leadtime::Error& e) {
    EXPECT_NE(std::string(e.what()).find(file().string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("at least 32"), std::string::npos) << e.what();
  }
  write("0123456789abcdef0123456789abcdef!\n");
  EXPECT_THROW((void)load_or_create_token(file(), created), leadtime::Error);
  write("0123456789abcdef0123456789abcdef\nsecond line\n");
  EXPECT_THROW((void)load_or_create_token(file(), created), leadtime::Error);
}

}  // namespace
