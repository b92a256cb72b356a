#include <gtest/gtest.h>

#include "server/http/replay_socket.hpp"

using leadtime::server::apply_replay_control;
using leadtime::server::ReplayClock;

TEST(ReplayClock, AdvancesAtItsSpeedAndWaitsAtTheEnd) {
  ReplayClock c;
  c.speed = 0.25;
  for (int i = 0; i < 100; ++i) c.advance(0.016, 10.0);
  EXPECT_NEAR(c.position_s, 0.4, 1e-12);  // 1.6 s of wall time at a quarter
  c.paused = true;
  c.advance(5.0, 10.0);
  EXPECT_NEAR(c.position_s, 0.4, 1e-12);
  c.paused = false;
  c.speed = 4.0;
  c.advance(3.0, 10.0);
  EXPECT_DOUBLE_EQ(c.position_s, 10.0);
  EXPECT_TRUE(c.paused) << "at its end a replay pauses";
}

TEST(ReplayControl, TakesSpeedPauseAndSeekTogether) {
  ReplayClock c;
  EXPECT_EQ(apply_replay_control(R"({"type":"replay","speed":0.1,"paused":true,"seek_s":2.5})", 4.0, c), "");
  EXPECT_DOUBLE_EQ(c.speed, 0.1);
  EXPECT_TRUE(c.paused);
  EXPECT_DOUBLE_EQ(c.position_s, 2.5);
  EXPECT_EQ(apply_replay_control(R"({"type":"replay","paused":false})", 4.0, c), "");
  EXPECT_FALSE(c.paused);
  EXPECT_DOUBLE_EQ(c.speed, 0.1) << "fields left out stay";
}

TEST(ReplayControl, ABadFieldIsNamedAndChangesNothing) {
  ReplayClock c;
  c.position_s = 1.0;
  const auto refused = [&](const char* text, const char* field) {
    const std::string e = apply_replay_control(text, 4.0, c);
    EXPECT_NE(e.find(field), std::string::npos) << text << " → " << e;
  };
  refused(R"({"type":"replay","speed":4.5,"seek_s":0})", "'speed'");
  refused(R"({"type":"replay","speed":0.05})", "'speed'");
  refused(R"({"type":"replay","seek_s":4.1})", "'seek_s'");
  refused(R"({"type":"replay","paused":"yes"})", "'paused'");
  refused(R"({"type":"input","speed":1})", "'type'");
  refused(R"({"speed":1})", "'type'");
  refused(R"({"type":"replay","rewind":true})", "'rewind'");
  EXPECT_NE(apply_replay_control("[1]", 4.0, c), "");
  EXPECT_NE(apply_replay_control("{", 4.0, c).find("not JSON"), std::string::npos);
  EXPECT_DOUBLE_EQ(c.position_s, 1.0);
  EXPECT_DOUBLE_EQ(c.speed, 1.0);
  EXPECT_FALSE(c.paused);
}
