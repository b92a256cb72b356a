#include "server/config/server_config.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "shared/core/error.hpp"

namespace leadtime::server {
namespace {

namespace fs = std::filesystem;

class ConfigFile {
 public:
  explicit ConfigFile(const std::string& text)
      : path_(fs::temp_directory_path() / ("leadtime-config-" + std::to_string(::getpid()) + ".json")) {
    std::ofstream(path_) << text;
  }
  ~ConfigFile() { fs::remove(path_); }
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string error_of(const std::string& text) {
  ConfigFile f(text);
  try {
    (void)load_config_file(f.path(), default_config());
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ServerConfig, ReadsEveryFieldOverTheDefaults) {
  ConfigFile f(R"({"http_port": 9000, "db_path": "x/y.db", "agent": "10.0.0.2:7200", "virtual_delay_ms": 250,
                  "command_rate_hz": 50, "robot": {"max_speed_mps": 0.8},
                  "experimenter_token_file": "t/exp.token", "open_practice": true})");
  const ServerConfig c = load_config_file(f.path(), default_config());
  EXPECT_EQ(c.http_port, 9000);
  EXPECT_EQ(c.db_path, "x/y.db");
  EXPECT_EQ(c.agent.to_string(), "10.0.0.2:7200");
  EXPECT_EQ(c.virtual_delay.count(), 250);
  EXPECT_DOUBLE_EQ(c.command_rate_hz, 50.0);
  EXPECT_DOUBLE_EQ(c.robot.max_speed_mps, 0.8);
  EXPECT_DOUBLE_EQ(c.robot.max_accel_mps2, drive::Params{}.max_accel_mps2);  // untouched default
  EXPECT_EQ(c.http_address, "127.0.0.1");
  EXPECT_EQ(c.experimenter_token_file, "t/exp.token");
  EXPECT_TRUE(c.open_practice);
  EXPECT_FALSE(default_config().open_practice);
}

TEST(ServerConfig, ErrorsNameTheFileAndTheField) {
  const std::string unknown = error_of(R"({"http_prot": 1})");
  EXPECT_NE(unknown.find("leadtime-config-"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("unknown field 'http_prot'"), std::string::npos) << unknown;
  EXPECT_NE(error_of(R"({"http_port": "80"})").find("field 'http_port'"), std::string::npos);
  EXPECT_NE(error_of(R"({"http_port": 70000})").find("field 'http_port'"), std::string::npos);
  EXPECT_NE(error_of(R"({"virtual_delay_ms": 2.5})").find("field 'virtual_delay_ms'"), std::string::npos);
  EXPECT_NE(error_of(R"({"agent": "somewhere"})").find("field 'agent'"), std::string::npos);
  EXPECT_NE(error_of(R"({"robot": {"max_speed_mps": -1}})").find("robot: field 'max_speed_mps'"), std::string::npos);
  EXPECT_NE(error_of(R"({"robot": {"wheels": 3}})").find("unknown field 'wheels'"), std::string::npos);
  EXPECT_NE(error_of(R"({"open_practice": 1})").find("field 'open_practice' must be true or false"), std::string::npos);
  EXPECT_NE(error_of(R"([1, 2])").find("top level"), std::string::npos);
  EXPECT_NE(error_of(R"({"http_port": )").find("not valid JSON"), std::string::npos);
}

TEST(ServerConfig, ExportsGoBesideTheDatabaseUnlessAFolderIsGiven) {
  ServerConfig c = default_config();
  c.db_path = "var/x/leadtime.db";
  EXPECT_EQ(exports_folder(c), fs::path("var/x/exports"));
  ConfigFile f(R"({"exports_dir": "/srv/leadtime-exports"})");
  c = load_config_file(f.path(), c);
  EXPECT_EQ(exports_folder(c), fs::path("/srv/leadtime-exports"));
  EXPECT_NE(error_of(R"({"exports_dir": ""})").find("field 'exports_dir' must not be empty"), std::string::npos);
  EXPECT_NE(error_of(R"({"exports_dir": 3})").find("field 'exports_dir' must be a string"), std::string::npos);
}

TEST(ServerConfig, AMissingFileIsNamed) {
  try {
    (void)load_config_file("/nonexistent/leadtime.json", default_config());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/leadtime.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace leadtime::server
