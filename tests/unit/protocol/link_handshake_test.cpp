#include <gtest/gtest.h>

#include <vector>

#include "shared/protocol/link_initiator.hpp"
#include "shared/protocol/link_responder.hpp"
#include "shared/protocol/outbox.hpp"
#include "tests/support/test_key.hpp"

namespace leadtime::wire {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;
using Bytes = std::vector<std::byte>;

PeerAddress address_of(std::uint16_t port) {
  PeerAddress a;
  a.address[15] = 1;
  a.port = port;
  return a;
}

Bytes reply_of(const LinkResponder& r) {
  const std::span<const std::byte> reply = r.reply();
  return Bytes(reply.begin(), reply.end());
}

// A server's end and an agent's end of one session, joined by hand.
struct Handshake {
  LinkKey key = testing::test_key();
  LinkInitiator server{key, 7};
  LinkResponder agent{key, 150ms};
  Outbox server_out{1000};
  Outbox agent_out{5000};
  PeerAddress server_at = address_of(7000);
  Datagram d;

  Bytes seal_server(const Payload& p, nanoseconds now = 1s) {
    EXPECT_TRUE(server_out.push(std::holds_alternative<Hello>(p) ? server.hello_seal() : server.seal(), now, p));
    Bytes out;
    server_out.drain([&](std::span<const std::byte> b) { out.assign(b.begin(), b.end()); });
    return out;
  }
  Bytes seal_agent(const Payload& p, nanoseconds now = 1s) {
    EXPECT_TRUE(agent_out.push(agent.seal(), now, p));
    Bytes out;
    agent_out.drain([&](std::span<const std::byte> b) { out.assign(b.begin(), b.end()); });
    return out;
  }
  // Hello, welcome, and the first bound datagram (a time request) that completes it at the agent.
  void make(nanoseconds now = 1s) {
    ASSERT_TRUE(server.begin());
    ASSERT_EQ(agent.open(now, seal_server(server.hello(), now), server_at, d), ReceiveVerdict::ok);
    const Bytes welcome = reply_of(agent);
    ASSERT_FALSE(welcome.empty());
    ASSERT_EQ(server.open(welcome, d), ReceiveVerdict::ok);
    ASSERT_TRUE(server.bound());
    ASSERT_EQ(agent.open(now, seal_server(TimeRequest{}, now), server_at, d), ReceiveVerdict::ok);
    ASSERT_TRUE(agent.rebound());
  }
};

DriveCommand drive_at(nanoseconds exec_time, std::uint64_t sequence) {
  DriveCommand c;
  c.exec_time = exec_time;
  c.speed_mps = 1.0;
  c.sequence = sequence;
  return c;
}

TEST(LinkHandshake, HelloWelcomeAndTheFirstBoundDatagramLinkBothEnds) {
  Handshake h;
  EXPECT_FALSE(h.agent.linked());
  h.make();
  EXPECT_TRUE(h.agent.linked());
  EXPECT_EQ(h.agent.peer(), h.server_at);
  EXPECT_EQ(h.agent.session_id(), 7u);
  EXPECT_EQ(h.agent.handshakes(), 1u);
  EXPECT_EQ(h.server.handshakes(), 1u);
  EXPECT_FALSE(h.server.bound_event().agent_restarted);  // the first run it has seen
  // Both ways now under the session key.
  EXPECT_EQ(h.agent.open(1s, h.seal_server(drive_at(1100ms, 1)), h.server_at, h.d), ReceiveVerdict::ok);
  EXPECT_EQ(h.server.open(h.seal_agent(Odometry{}), h.d), ReceiveVerdict::ok);
  EXPECT_EQ(h.agent.counters().refused(), 0u);
  EXPECT_EQ(h.server.counters().refused(), 0u);
}

TEST(LinkHandshake, ARepeatedHelloGetsTheSameWelcomeAndTheLinkStays) {
  Handshake h;
  h.make();
  const std::uint32_t binding = h.agent.seal().binding;
  ASSERT_EQ(h.agent.open(2s, h.seal_server(h.server.hello()), h.server_at, h.d), ReceiveVerdict::ok);
  const Bytes again = reply_of(h.agent);
  Datagram w;
  ASSERT_EQ(h.server.open(again, w), ReceiveVerdict::ok);
  EXPECT_EQ(w.header.binding, binding);
  EXPECT_FALSE(h.server.bound_event().now);  // nothing new
  EXPECT_EQ(h.agent.seal().binding, binding);
  EXPECT_TRUE(h.agent.linked());
}

TEST(LinkHandshake, AFreshAgentActsOnNoneOfAnEarlierRunsRecording) {
  Handshake first;
  first.make();
  std::vector<Bytes> recording;
  recording.push_back(first.seal_server(first.server.hello()));
  for (std::uint64_t i = 1; i <= 40; ++i) recording.push_back(first.seal_server(drive_at(1s + 50ms * i, i)));

  // The agent restarts; the recording comes back 15 minutes later, from another address.
  LinkResponder fresh(first.key, 150ms);
  const PeerAddress attacker = address_of(9999);
  Datagram d;
  int welcomes = 0;
  for (const Bytes& b : recording) {
    const ReceiveVerdict v = fresh.open(15min, b, attacker, d);
    if (std::holds_alternative<Hello>(d.payload) && v == ReceiveVerdict::ok) welcomes += !fresh.reply().empty();
  }
  EXPECT_FALSE(fresh.linked());
  EXPECT_EQ(fresh.counters().accepted(), 1u);  // the hello, answered with a welcome no one can use without the key
  EXPECT_EQ(welcomes, 1);
  EXPECT_EQ(fresh.counters().get(ReceiveVerdict::unbound), 40u);
  // Before any hello at all: no handshake.
  LinkResponder fresher(first.key, 150ms);
  EXPECT_EQ(fresher.open(15min, recording[1], attacker, d), ReceiveVerdict::no_handshake);
}

TEST(LinkHandshake, ACopyFromAnotherAddressIsRefusedWithoutUsingUpItsNumber) {
  Handshake h;
  h.make();
  const Bytes c = h.seal_server(drive_at(1100ms, 1));
  EXPECT_EQ(h.agent.open(1s, c, address_of(9999), h.d), ReceiveVerdict::wrong_peer);
  EXPECT_EQ(h.agent.open(1s, c, h.server_at, h.d), ReceiveVerdict::ok);
  EXPECT_EQ(h.agent.open(1s, c, h.server_at, h.d), ReceiveVerdict::replayed);
}

TEST(LinkHandshake, ACommandMoreThanTheGracePastIsExpired) {
  Handshake h;
  h.make(10s);
  EXPECT_EQ(h.agent.open(10s, h.seal_server(drive_at(10s - 150ms, 1)), h.server_at, h.d), ReceiveVerdict::ok);
  EXPECT_EQ(h.agent.open(10s, h.seal_server(drive_at(10s - 151ms, 2)), h.server_at, h.d), ReceiveVerdict::expired);
  ArmCommand arm;
  arm.exec_time = 9s;
  arm.sequence = 1;
  EXPECT_EQ(h.agent.open(10s, h.seal_server(arm), h.server_at, h.d), ReceiveVerdict::expired);
  EXPECT_EQ(h.agent.counters().get(ReceiveVerdict::expired), 2u);
}

TEST(LinkHandshake, AWelcomeToNoHelloUnderWayIsWrongNonceAndARestartIsSeen) {
  Handshake h;
  h.make();
  // A recording of that welcome, offered to the server's next handshake.
  ASSERT_EQ(h.agent.open(2s, h.seal_server(h.server.hello()), h.server_at, h.d), ReceiveVerdict::ok);
  const Bytes old_welcome = reply_of(h.agent);
  ASSERT_TRUE(h.server.begin());
  EXPECT_EQ(h.server.open(old_welcome, h.d), ReceiveVerdict::wrong_nonce);

  // The agent restarted: another run answers the new hello.
  LinkResponder restarted(h.key, 150ms);
  ASSERT_EQ(restarted.open(3s, h.seal_server(h.server.hello()), h.server_at, h.d), ReceiveVerdict::ok);
  const Bytes welcome = reply_of(restarted);
  ASSERT_EQ(h.server.open(welcome, h.d), ReceiveVerdict::ok);
  EXPECT_TRUE(h.server.bound_event().now);
  EXPECT_TRUE(h.server.bound_event().agent_restarted);
  EXPECT_TRUE(h.server.bound_event().fresh_session);
  EXPECT_EQ(h.server.handshakes(), 2u);
  // The old run's reports no longer open at the server.
  EXPECT_EQ(h.server.open(h.seal_agent(Odometry{}), h.d), ReceiveVerdict::unbound);
}

TEST(LinkHandshake, AWelcomeWithAnotherKeyIsForged) {
  Handshake h;
  ASSERT_TRUE(h.server.begin());
  std::array<std::byte, 32> other{};
  other.fill(std::byte{9});
  const LinkKey wrong(other);
  LinkResponder impostor(wrong, 150ms);
  // Its hello check fails first: it cannot even read the server's hello.
  EXPECT_EQ(impostor.open(1s, h.seal_server(h.server.hello()), h.server_at, h.d), ReceiveVerdict::forged);
  EXPECT_TRUE(impostor.reply().empty());
  EXPECT_FALSE(h.server.bound());
}

}  // namespace
}  // namespace leadtime::wire
