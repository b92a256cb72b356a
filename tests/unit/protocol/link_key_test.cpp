#include "shared/protocol/link_key.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>
#include <string>
#include <vector>

#include "shared/core/error.hpp"

namespace leadtime::wire {
namespace {

namespace fs = std::filesystem;

std::vector<std::byte> filled(std::size_t n, char c) { return std::vector<std::byte>(n, static_cast<std::byte>(c)); }

// A private directory per test, removed afterwards.
class LinkKeyFile : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("leadtime-link-key-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::permissions(dir_ / "key", fs::perms::owner_all, ignored);
    fs::remove_all(dir_, ignored);
  }
  fs::path write(const std::string& content) const {
    const fs::path file = dir_ / "key";
    std::ofstream(file, std::ios::binary) << content;
    return file;
  }
  // The message of the leadtime::Error that loading `file` throws.
  static std::string load_error(const fs::path& file) {
    try {
      (void)LinkKey::load(file);
    } catch (const Error& e) {
      return e.what();
    }
    ADD_FAILURE() << "loading " << file << " did not throw";
    return {};
  }

  fs::path dir_;
};

TEST_F(LinkKeyFile, ReadsEveryRawByteIncludingATrailingNewline) {
  std::string secret(32, 'k');
  secret[7] = '\0';
  secret += '\n';
  const LinkKey key = LinkKey::load(write(secret));
  ASSERT_EQ(key.size(), 33u);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(key.bytes().data()), key.size()), secret);
}

TEST_F(LinkKeyFile, AcceptsThirtyTwoToOneThousandTwentyFourBytes) {
  EXPECT_EQ(LinkKey::load(write(std::string(32, 'a'))).size(), 32u);
  EXPECT_EQ(LinkKey::load(write(std::string(1024, 'a'))).size(), 1024u);
}

TEST_F(LinkKeyFile, MissingFileIsNamed) {
  const fs::path file = dir_ / "absent";
  const std::string message = load_error(file);
  EXPECT_NE(message.find("link key '" + file.string() + "'"), std::string::npos) << message;
  EXPECT_NE(message.find("No such file"), std::string::npos) << message;
}

TEST_F(LinkKeyFile, UnreadableFileIsNamed) {
  // A directory opens but cannot be read, even for root.
  const std::string message = load_error(dir_);
  EXPECT_NE(message.find("link key '" + dir_.string() + "'"), std::string::npos) << message;
  EXPECT_NE(message.find("cannot read"), std::string::npos) << message;
}

TEST_F(LinkKeyFile, ThirtyOneBytesAreTooFewAndTheMessageSaysHowToMakeAKey) {
  const fs::path file = write(std::string(31, 'Q'));
  const std::string message = load_error(file);
  EXPECT_EQ(message, "link key '" + file.string() + "': 31 bytes, at least 32 needed (make one with: head -c 32 " +
                         "/dev/urandom > " + file.string() + ")");
  EXPECT_EQ(message.find("QQQ"), std::string::npos) << "the message must not show the key";
}

TEST_F(LinkKeyFile, EmptyFileIsTooShort) {
  const std::string message = load_error(write(""));
  EXPECT_NE(message.find(": 0 bytes, at least 32 needed"), std::string::npos) << message;
}

TEST_F(LinkKeyFile, MoreThanOneThousandTwentyFourBytesAreRefused) {
  const fs::path file = write(std::string(1025, 'a'));
  const std::string message = load_error(file);
  EXPECT_NE(message.find(file.string()), std::string::npos) << message;
  EXPECT_NE(message.find("more than 1024 bytes"), std::string::npos) << message;
}

TEST(LinkKeyBytes, HoldsAGivenSecretAndRefusesOneOfTheWrongSize) {
  const auto secret = filled(40, 'x');
  const LinkKey key(secret);
  EXPECT_TRUE(std::equal(key.bytes().begin(), key.bytes().end(), secret.begin(), secret.end()));
  EXPECT_THROW(LinkKey(filled(31, 'x')), Error);
  EXPECT_THROW(LinkKey(filled(1025, 'x')), Error);
}

TEST(LinkKeyBytes, MovingLeavesTheSourceEmpty) {
  const auto secret = filled(32, 'm');
  LinkKey from(secret);
  const LinkKey to(std::move(from));
  EXPECT_EQ(to.size(), 32u);
  EXPECT_EQ(from.size(), 0u);  // NOLINT(bugprone-use-after-move): what a move leaves is the point
  EXPECT_TRUE(std::equal(to.bytes().begin(), to.bytes().end(), secret.begin(), secret.end()));
}

}  // namespace
}  // namespace leadtime::wire
