#include "server/config/config_digest.hpp"

#include <gtest/gtest.h>

#include <set>

namespace leadtime::server {
namespace {

TEST(ConfigDigest, SameConfigGivesTheSameHash) {
  const ServerConfig a = default_config();
  const ServerConfig b = default_config();
  const std::string h = config_sha256(a);
  EXPECT_EQ(h.size(), 64u);
  EXPECT_EQ(h.find_first_not_of("0123456789abcdef"), std::string::npos) << h;
  EXPECT_EQ(h, config_sha256(b));
  EXPECT_EQ(h, config_sha256(a));  // and again: nothing in it depends on time or order
}

TEST(ConfigDigest, EachChangedOptionChangesTheHash) {
  const ServerConfig base = default_config();
  std::vector<ServerConfig> changed(10, base);
  changed[0].virtual_delay = std::chrono::milliseconds(101);
  changed[1].adaptive_virtual_delay = true;
  changed[2].command_rate_hz = 20.5;
  changed[3].haptics.forces.spring_x_n_per_m += 1e-9;  // the smallest change still counts
  changed[4].robot.radius_m = 0.3;
  changed[5].emulate_to_agent = link::LinkProfile::preset("lan");
  changed[6].catching.informed = false;
  changed[7].input_timeout = std::chrono::milliseconds(999);
  changed[8].map_path = "shared/data/maps/office.map";
  changed[9].agent.port = 7101;
  std::set<std::string> hashes{config_sha256(base)};
  for (const auto& c : changed) hashes.insert(config_sha256(c));
  EXPECT_EQ(hashes.size(), changed.size() + 1);  // all different, from the base and from each other
}

TEST(ConfigDigest, TheHashIsOfTheCanonicalJson) {
  const ServerConfig c = default_config();
  const nlohmann::json j = effective_config_json(c);
  const std::string text = j.dump();
  EXPECT_EQ(nlohmann::json::parse(text).dump(), text);  // read back and written again: the same text
  EXPECT_EQ(config_sha256(c), sha256_hex(text));
  // Keys come out sorted, at every level.
  EXPECT_LT(text.find("\"adaptive_virtual_delay\""), text.find("\"virtual_delay_ms\""));
  EXPECT_EQ(j["virtual_delay_ms"], 100);
  EXPECT_EQ(j["haptics"]["rate_hz"], 1000.0);
  EXPECT_TRUE(j["link_emulation"]["to_agent"].is_null());
  // A known vector: SHA-256("abc").
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

}  // namespace
}  // namespace leadtime::server
