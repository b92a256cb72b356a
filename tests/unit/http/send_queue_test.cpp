#include "server/http/send_queue.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace leadtime::server {
namespace {

SendQueue::Frame frame_of(const std::string& text, FrameKind kind) {
  return {std::make_shared<const std::string>(text), kind, SendQueue::Encoding::text};
}

// Writes every frame the queue holds, in order.
std::vector<std::string> drain(SendQueue& q) {
  std::vector<std::string> out;
  while (!q.empty()) {
    q.start_writing();
    out.push_back(*q.front().bytes);
    q.written();
  }
  return out;
}

TEST(SendQueue, ANewerStateFrameReplacesTheOneWaitingAndMessagesKeepTheirPlace) {
  SendQueue q(8);
  q.push(frame_of("role", FrameKind::message));
  q.start_writing();  // the role frame is being written
  for (int i = 1; i <= 100; ++i) q.push(frame_of("state " + std::to_string(i), FrameKind::state));
  EXPECT_EQ(q.size(), 2u);  // the role frame and one state frame
  q.push(frame_of("scene", FrameKind::message));
  q.push(frame_of("state 101", FrameKind::state));  // takes the waiting state's place, before the scene
  q.push(frame_of("error", FrameKind::message));
  EXPECT_EQ(q.size(), 4u);
  q.written();
  EXPECT_EQ(drain(q), (std::vector<std::string>{"state 101", "scene", "error"}));
}

TEST(SendQueue, TheFrameBeingWrittenIsNeverReplaced) {
  SendQueue q(8);
  q.push(frame_of("state 1", FrameKind::state));
  q.start_writing();
  q.push(frame_of("state 2", FrameKind::state));
  q.push(frame_of("state 3", FrameKind::state));
  EXPECT_EQ(*q.front().bytes, "state 1");
  EXPECT_EQ(q.size(), 2u);
  q.written();
  EXPECT_EQ(drain(q), (std::vector<std::string>{"state 3"}));
}

TEST(SendQueue, AFullQueueDropsItsStalestWaitingFrame) {
  SendQueue q(8);
  q.push(frame_of("m0", FrameKind::message));
  q.start_writing();
  for (int i = 1; i <= 20; ++i) q.push(frame_of("m" + std::to_string(i), FrameKind::message));
  EXPECT_EQ(q.size(), 8u);
  EXPECT_EQ(drain(q), (std::vector<std::string>{"m0", "m14", "m15", "m16", "m17", "m18", "m19", "m20"}));
}

TEST(SendQueue, ClearedWhenThePeerIsGone) {
  SendQueue q(4);
  q.push(frame_of("a", FrameKind::message));
  q.start_writing();
  q.push(frame_of("b", FrameKind::state));
  q.clear();
  EXPECT_TRUE(q.empty());
  EXPECT_FALSE(q.writing());
  // A limit under two holds the frame being written and one waiting.
  EXPECT_EQ(SendQueue(0).limit(), 2u);
}

TEST(SendQueue, KeepsEachFramesEncoding) {
  SendQueue q(8);
  q.push({std::make_shared<const std::string>("hello"), FrameKind::message, SendQueue::Encoding::text});
  q.push({std::make_shared<const std::string>("\x01\x02"), FrameKind::state, SendQueue::Encoding::binary});
  q.start_writing();
  EXPECT_EQ(q.front().encoding, SendQueue::Encoding::text);
  q.written();
  EXPECT_EQ(q.front().encoding, SendQueue::Encoding::binary);
  EXPECT_EQ(q.front().kind, FrameKind::state);
}

}  // namespace
}  // namespace leadtime::server
