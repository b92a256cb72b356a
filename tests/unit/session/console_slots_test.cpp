// The consoles' slots of a session: observers never take an operator's,
// observers are bounded per session and per client address, and every
// refusal is counted by the limit it met.
#include "server/session/console_slots.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <vector>

namespace leadtime::server {
namespace {

struct SilentConsole final : StateSink {
  void send_frame(std::shared_ptr<const std::string>, FrameKind) override { ++frames; }
  void session_ended() override {}
  void access_revoked(const std::string&) override { ++revoked; }
  int frames = 0;
  int revoked = 0;
};

constexpr ConsoleLimits small_limits{2, 5, 3};

TEST(ConsoleSlots, ObserversNeverTakeTheOperatorsSlots) {
  ConsoleSlots slots(small_limits);
  std::vector<std::shared_ptr<SilentConsole>> held;
  const auto join = [&](ConsoleRole role, const std::string& address) {
    held.push_back(std::make_shared<SilentConsole>());
    return slots.add(held.back(), role, address, 4);
  };
  // Five observers fill the session's observer slots (from two addresses, within theirs).
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(join(ConsoleRole::observer, i < 3 ? "10.0.0.1" : "10.0.0.2"));
  const Admission sixth = join(ConsoleRole::observer, "10.0.0.3");
  ASSERT_FALSE(sixth);
  EXPECT_EQ(sixth.reason(), Refused::too_many);
  EXPECT_EQ(sixth.message(), "too many observers in session 4 (5)");
  // Both operator slots are still free; a third operator is refused.
  EXPECT_TRUE(join(ConsoleRole::operator_console, "10.0.0.1"));
  EXPECT_TRUE(join(ConsoleRole::operator_console, "10.0.0.1"));
  const Admission third = join(ConsoleRole::operator_console, "10.0.0.9");
  ASSERT_FALSE(third);
  EXPECT_EQ(third.message(), "too many operator consoles in session 4 (2)");
  const ConsoleCounts c = slots.counts();
  EXPECT_EQ(c.operators, 2u);
  EXPECT_EQ(c.observers, 5u);
  EXPECT_EQ(c.refused_observers_per_session, 1u);
  EXPECT_EQ(c.refused_operators, 1u);
  EXPECT_EQ(c.refused_observers_per_address, 0u);
}

TEST(ConsoleSlots, ObserversAreBoundedPerAddressAndAGoneOneFreesItsSlot) {
  ConsoleSlots slots(small_limits);
  std::vector<std::shared_ptr<SilentConsole>> held;
  for (int i = 0; i < 3; ++i) {
    held.push_back(std::make_shared<SilentConsole>());
    ASSERT_TRUE(slots.add(held.back(), ConsoleRole::observer, "10.0.0.1", 9));
  }
  auto fourth = std::make_shared<SilentConsole>();
  const Admission refused = slots.add(fourth, ConsoleRole::observer, "10.0.0.1", 9);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.message(), "too many observers from 10.0.0.1 (3)");
  EXPECT_TRUE(slots.add(fourth, ConsoleRole::observer, "10.0.0.2", 9));
  EXPECT_EQ(slots.counts().refused_observers_per_address, 1u);
  // A console that is gone holds no slot.
  held.erase(held.begin());
  auto again = std::make_shared<SilentConsole>();
  EXPECT_TRUE(slots.add(again, ConsoleRole::observer, "10.0.0.1", 9));
  EXPECT_EQ(slots.counts().observers, 4u);
  // Frames go to every console there.
  slots.for_each([](StateSink& s) { s.send_frame(nullptr, FrameKind::state); });
  EXPECT_EQ(again->frames, 1);
  EXPECT_EQ(fourth->frames, 1);
  slots.count_slow_close();
  EXPECT_EQ(slots.counts().closed_slow, 1u);
}

// A re-issued join link: every operator console is told and forgotten, no observer.
TEST(ConsoleSlots, RemovingTheOperatorsTellsEachAndLeavesTheObservers) {
  ConsoleSlots slots(small_limits);
  std::vector<std::shared_ptr<SilentConsole>> held;
  for (const ConsoleRole role : {ConsoleRole::operator_console, ConsoleRole::operator_console, ConsoleRole::observer}) {
    held.push_back(std::make_shared<SilentConsole>());
    ASSERT_TRUE(slots.add(held.back(), role, "10.0.0.1", 4));
  }
  EXPECT_EQ(slots.operators(), 2u);
  slots.remove_role(ConsoleRole::operator_console, [](StateSink& s) { s.access_revoked("re-issued"); });
  EXPECT_EQ(slots.operators(), 0u);
  EXPECT_EQ(slots.counts().observers, 1u);
  EXPECT_EQ(held[0]->revoked + held[1]->revoked + held[2]->revoked, 2);
  EXPECT_EQ(held[2]->revoked, 0);
}

}  // namespace
}  // namespace leadtime::server
