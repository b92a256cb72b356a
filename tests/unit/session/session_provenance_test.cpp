#include "server/session/session_provenance.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "server/config/config_digest.hpp"

namespace leadtime::server {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

struct Kept final : storage::RecordSink {
  std::vector<storage::Record> records;
  bool record(storage::Record r) override {
    records.push_back(std::move(r));
    return true;
  }
  [[nodiscard]] std::vector<json> events() const {
    std::vector<json> out;
    for (const auto& r : records) {
      if (const auto* e = std::get_if<storage::EventRecord>(&r)) {
        EXPECT_EQ(e->kind, "provenance");
        out.push_back(json::parse(e->detail));
      }
    }
    return out;
  }
  [[nodiscard]] std::size_t rows() const {
    std::size_t n = 0;
    for (const auto& r : records) n += std::holds_alternative<storage::ProvenanceRecord>(r) ? 1 : 0;
    return n;
  }
};

TEST(SessionProvenance, TheFirstRowCarriesTheSetUp) {
  ServerConfig config = default_config();
  config.virtual_delay = 250ms;
  config.emulate_to_agent = link::LinkProfile::parse("delay=40ms,loss=0.01,seed=3");
  Kept kept;
  SessionProvenance p(7, config, Endpoint{"127.0.0.1", 7200}, kept);
  const auto row = p.row(5s);
  EXPECT_EQ(row.session_id, 7);
  EXPECT_EQ(row.at, 5s);
  EXPECT_EQ(row.config_sha256, config_sha256(config));
  EXPECT_DOUBLE_EQ(row.tau_v_ms, 250.0);
  EXPECT_TRUE(row.input_device.empty());
  EXPECT_TRUE(row.stereo_mode.empty());
  const json link = json::parse(row.link_json);
  EXPECT_EQ(link["agent"], "127.0.0.1:7200");
  EXPECT_EQ(link["command_rate_hz"], 20.0);
  EXPECT_EQ(link["input_timeout_ms"], 1000);
  EXPECT_EQ(link["emulated_to_agent"], config.emulate_to_agent->to_string());
  EXPECT_TRUE(link["emulated_from_agent"].is_null());
  p.record_start(5s);
  ASSERT_EQ(kept.events().size(), 1u);
  EXPECT_EQ(kept.events()[0]["change"], "start");
  EXPECT_EQ(kept.events()[0]["tau_v_ms"], 250.0);
  EXPECT_EQ(kept.rows(), 0u);  // the first row is written by whoever made the session
}

TEST(SessionProvenance, OnlyChangesAreRecordedEachWithTheWholeState) {
  Kept kept;
  SessionProvenance p(1, default_config(), Endpoint{"127.0.0.1", 7100}, kept);
  for (int i = 0; i < 30; ++i) p.note_input_device(1s + 33ms * i, "keyboard", "console");
  EXPECT_EQ(kept.rows(), 1u);
  p.note_input_device(3s, "sim", "bridge");
  p.note_client(4s, ClientInfo{"anaglyph", "console", "0.1.0"});
  p.note_client(5s, ClientInfo{"anaglyph", "console", "0.1.0"});  // the same mode again: nothing
  p.note_client(6s, ClientInfo{"xr", "console", "0.1.0"});
  EXPECT_EQ(kept.rows(), 4u);
  const auto events = kept.events();
  ASSERT_EQ(events.size(), 4u);
  EXPECT_EQ(events[0]["change"], "input_device");
  EXPECT_EQ(events[0]["input_device"], "keyboard");
  EXPECT_TRUE(events[0]["previous"].is_null());
  EXPECT_EQ(events[1]["input_device"], "sim");
  EXPECT_EQ(events[1]["via"], "bridge");
  EXPECT_EQ(events[1]["previous"], "keyboard");
  EXPECT_EQ(events[2]["change"], "stereo_mode");
  EXPECT_EQ(events[2]["stereo_mode"], "anaglyph");
  EXPECT_EQ(events[2]["input_device"], "sim");
  EXPECT_EQ(events[2]["client_version"], "0.1.0");
  EXPECT_EQ(events[3]["stereo_mode"], "xr");
  EXPECT_EQ(events[3]["previous"], "anaglyph");
  const auto& last = std::get<storage::ProvenanceRecord>(kept.records[kept.records.size() - 2]);
  EXPECT_EQ(last.at, 6s);
  EXPECT_EQ(last.input_device, "sim");
  EXPECT_EQ(last.stereo_mode, "xr");
}

}  // namespace
}  // namespace leadtime::server
