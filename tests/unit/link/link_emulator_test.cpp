#include "shared/link/link_emulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "shared/core/error.hpp"

namespace leadtime::link {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;

// What the receiving side saw of one datagram copy.
struct Arrival {
  std::uint64_t index = 0;
  nanoseconds sent{0};
  nanoseconds due{0};
  bool operator==(const Arrival&) const = default;
  [[nodiscard]] double delay_ms() const { return static_cast<double>((due - sent).count()) / 1e6; }
};

// Sends `count` datagrams, one every `period`, each carrying its index and
// send time, and collects what comes out on a virtual clock that stops at
// every send and finally drains the link.
std::vector<Arrival> run(LinkEmulator& link, std::size_t count, nanoseconds period) {
  std::vector<Arrival> out;
  out.reserve(count + count / 8 + 16);
  const auto receive = [&](std::span<const std::byte> bytes, nanoseconds due) {
    Arrival a;
    std::int64_t sent_ns = 0;
    std::memcpy(&a.index, bytes.data(), sizeof a.index);
    std::memcpy(&sent_ns, bytes.data() + 8, sizeof sent_ns);
    a.sent = nanoseconds{sent_ns};
    a.due = due;
    out.push_back(a);
  };
  std::array<std::byte, 16> buffer{};
  for (std::uint64_t i = 0; i < count; ++i) {
    const nanoseconds now = period * static_cast<std::int64_t>(i);
    link.deliver_due(now, receive);
    const std::int64_t now_ns = now.count();
    std::memcpy(buffer.data(), &i, sizeof i);
    std::memcpy(buffer.data() + 8, &now_ns, sizeof now_ns);
    link.submit(now, buffer);
  }
  link.deliver_due(nanoseconds::max(), receive);
  return out;
}

struct Moments {
  double mean = 0.0;
  double stddev = 0.0;
};

Moments delay_moments_ms(const std::vector<Arrival>& arrivals) {
  double sum = 0.0;
  double sum_sq = 0.0;
  for (const auto& a : arrivals) {
    sum += a.delay_ms();
    sum_sq += a.delay_ms() * a.delay_ms();
  }
  const double n = static_cast<double>(arrivals.size());
  const double mean = sum / n;
  return {mean, std::sqrt((sum_sq - n * mean * mean) / (n - 1.0))};
}

// Indices that never arrived, as a lost / kept flag per datagram.
std::vector<bool> lost_flags(const std::vector<Arrival>& arrivals, std::size_t count) {
  std::vector<bool> lost(count, true);
  for (const auto& a : arrivals) lost[a.index] = false;
  return lost;
}

struct LossRuns {
  double rate = 0.0;
  double mean_burst = 0.0;
};

LossRuns loss_runs(const std::vector<bool>& lost) {
  std::size_t losses = 0;
  std::size_t bursts = 0;
  for (std::size_t i = 0; i < lost.size(); ++i) {
    if (!lost[i]) continue;
    ++losses;
    if (i == 0 || !lost[i - 1]) ++bursts;
  }
  return {static_cast<double>(losses) / static_cast<double>(lost.size()),
          bursts == 0 ? 0.0 : static_cast<double>(losses) / static_cast<double>(bursts)};
}

void record(const char* key, double value) {
  ::testing::Test::RecordProperty(key, std::to_string(value));
}

TEST(LinkEmulator, PerfectProfileDeliversEverythingAtExactlyNowPlusDelayInOrder) {
  LinkEmulator link(LinkProfile{.delay = 25ms});
  std::vector<Arrival> out;
  std::array<std::byte, 8> buffer{};
  std::vector<nanoseconds> sent;
  for (std::uint64_t i = 0; i < 10'000; ++i) {
    // Three datagrams share each send time, to check ties keep submission order.
    const nanoseconds now = 7ms * static_cast<std::int64_t>(i / 3);
    link.deliver_due(now, [&](std::span<const std::byte> bytes, nanoseconds due) {
      Arrival a;
      std::memcpy(&a.index, bytes.data(), 8);
      a.sent = sent[a.index];
      a.due = due;
      out.push_back(a);
    });
    std::memcpy(buffer.data(), &i, 8);
    sent.push_back(now);
    link.submit(now, buffer);
  }
  link.deliver_due(nanoseconds::max(), [&](std::span<const std::byte> bytes, nanoseconds due) {
    Arrival a;
    std::memcpy(&a.index, bytes.data(), 8);
    a.sent = sent[a.index];
    a.due = due;
    out.push_back(a);
  });
  ASSERT_EQ(out.size(), 10'000u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    ASSERT_EQ(out[i].index, i);
    ASSERT_EQ(out[i].due, out[i].sent + 25ms);
  }
  const auto& s = link.statistics();
  EXPECT_EQ(s.submitted, 10'000u);
  EXPECT_EQ(s.delivered, 10'000u);
  EXPECT_EQ(s.lost + s.duplicated + s.reordered + s.dropped_queue_full + s.dropped_oversized, 0u);

  // "none" hands a datagram straight back at its own time.
  LinkEmulator none(LinkProfile::preset("none"));
  none.submit(5s, buffer);
  EXPECT_EQ(none.next_delivery_time(), 5s);
  EXPECT_EQ(none.deliver_due(5s, [](std::span<const std::byte>) {}), 1u);
}

TEST(LinkEmulator, NormalJitterHasTheProfilesMeanAndStandardDeviation) {
  auto profile = LinkProfile::parse("intercontinental,loss=0");
  LinkEmulator link(profile);
  const auto out = run(link, 100'000, 20ms);
  ASSERT_EQ(out.size(), 100'000u);
  const auto m = delay_moments_ms(out);
  record("normal_mean_ms", m.mean);
  record("normal_stddev_ms", m.stddev);
  // Standard errors over 100,000 samples: 0.095 ms on the mean, 0.067 ms on
  // the standard deviation; the tolerances are about five of them. Clamping at
  // 0 is 5 σ away and moves neither.
  EXPECT_NEAR(m.mean, 150.0, 0.5);
  EXPECT_NEAR(m.stddev, 30.0, 0.35);
}

TEST(LinkEmulator, JitterNeverMakesADelayNegative) {
  LinkEmulator link(LinkProfile::parse("delay=1ms,jitter=5ms,jitter_dist=normal"));
  const auto out = run(link, 100'000, 1ms);
  std::size_t at_send_time = 0;
  for (const auto& a : out) {
    ASSERT_GE(a.due, a.sent);
    if (a.due == a.sent) ++at_send_time;
  }
  // Everything the normal puts below zero lands at 0: Φ(−1/5) = 0.4207.
  const double share = static_cast<double>(at_send_time) / static_cast<double>(out.size());
  record("clamped_share", share);
  EXPECT_NEAR(share, 0.4207, 0.01);

  LinkEmulator heavy(LinkProfile::parse("delay=0ms,jitter=5ms,jitter_dist=pareto"));
  for (const auto& a : run(heavy, 20'000, 1ms)) ASSERT_GE(a.due, a.sent);
}

TEST(LinkEmulator, ParetoJitterKeepsTheMeanAndHasAHeavyTail) {
  constexpr double alpha = 3.0;
  constexpr double sigma_ms = 10.0;
  LinkEmulator link(LinkProfile::parse("delay=100ms,jitter=10ms,jitter_dist=pareto,jitter_tail=3.0"));
  const auto out = run(link, 100'000, 5ms);
  const auto m = delay_moments_ms(out);
  record("pareto_mean_ms", m.mean);
  EXPECT_NEAR(m.mean, 100.0, 0.2);  // standard error 0.032 ms

  // Lomax(α, λ) shifted by its mean m: with σ fixed, λ = σ(α−1)√((α−2)/α)
  // and m = λ/(α−1); P(jitter > x) = (1 + (x + m)/λ)^−α.
  const double lambda = sigma_ms * (alpha - 1.0) * std::sqrt((alpha - 2.0) / alpha);
  const double shift = lambda / (alpha - 1.0);
  double earliest = 1e300;
  std::size_t beyond_3_sigma = 0;
  for (const auto& a : out) {
    earliest = std::min(earliest, a.delay_ms());
    if (a.delay_ms() > 100.0 + 3.0 * sigma_ms) ++beyond_3_sigma;
  }
  EXPECT_GE(earliest, 100.0 - shift - 1e-6);
  EXPECT_LT(earliest, 100.0 - shift + 0.1);
  const double expected_tail = std::pow(1.0 + (3.0 * sigma_ms + shift) / lambda, -alpha);  // 0.0145
  const double tail = static_cast<double>(beyond_3_sigma) / static_cast<double>(out.size());
  record("pareto_share_beyond_3_sigma", tail);
  EXPECT_NEAR(tail, expected_tail, 0.1 * expected_tail);  // about 4 standard errors
  EXPECT_GT(tail, 10.0 * 0.00135);                        // ten times a normal's 3 σ tail

  // With a lighter tail (finite fourth moment) the sample σ settles: its
  // standard error here is about 1 %.
  LinkEmulator lighter(LinkProfile::parse("delay=100ms,jitter=10ms,jitter_dist=pareto,jitter_tail=6"));
  const auto m6 = delay_moments_ms(run(lighter, 100'000, 5ms));
  record("pareto6_stddev_ms", m6.stddev);
  EXPECT_NEAR(m6.mean, 100.0, 0.2);
  EXPECT_NEAR(m6.stddev, sigma_ms, 0.4);
}

TEST(LinkEmulator, IndependentLossRateMatchesTheProbability) {
  for (const double p : {0.02, 0.005}) {
    LinkProfile profile{.delay = 40ms, .loss_probability = p, .seed = 5};
    LinkEmulator link(profile);
    const auto out = run(link, 100'000, 20ms);
    const auto runs = loss_runs(lost_flags(out, 100'000));
    record(p == 0.02 ? "independent_loss_2pct" : "independent_loss_0.5pct", runs.rate);
    EXPECT_NEAR(runs.rate, p, 0.003);  // standard error 0.044 % at p = 2 %
    EXPECT_EQ(link.statistics().lost, 100'000u - out.size());
    // Independent losses make runs of mean 1 / (1 − p).
    EXPECT_NEAR(runs.mean_burst, 1.0 / (1.0 - p), 0.01);
  }
}

// The chain's expected loss rate and burst length, worked out here from the
// stationary distribution: π_B = p_gb / (p_gb + p_bg), π_G = 1 − π_B;
// P(lost) = π_G h_G + π_B h_B; a burst ends at a loss followed by a kept
// datagram, so mean burst = P(lost) / Σ_s π_s h_s Σ_s' T(s, s') (1 − h_s').
LossRuns expected_runs(const GilbertElliott& g) {
  const double bad = g.p_good_to_bad / (g.p_good_to_bad + g.p_bad_to_good);
  const std::array<double, 2> pi{1.0 - bad, bad};
  const std::array<double, 2> h{g.p_loss_good, g.p_loss_bad};
  const double t[2][2] = {{1.0 - g.p_good_to_bad, g.p_good_to_bad}, {g.p_bad_to_good, 1.0 - g.p_bad_to_good}};
  double lost = 0.0;
  double ends = 0.0;
  for (int s = 0; s < 2; ++s) {
    lost += pi[s] * h[s];
    for (int next = 0; next < 2; ++next) ends += pi[s] * h[s] * t[s][next] * (1.0 - h[next]);
  }
  return {lost, lost / ends};
}

TEST(LinkEmulator, GilbertElliottLossMatchesTheChainsRateAndBurstLength) {
  // Geostationary: π_B = 0.013158 / (0.013158 + 0.25) = 5 %, everything lost
  // in bad, so bursts are the bad runs, geometric with mean 1 / 0.25 = 4.
  LinkEmulator geo(LinkProfile::parse("geostationary,seed=21"));
  const auto out = run(geo, 200'000, 20ms);
  const auto runs = loss_runs(lost_flags(out, 200'000));
  record("geostationary_loss", runs.rate);
  record("geostationary_mean_burst", runs.mean_burst);
  const auto expected = expected_runs(*geo.profile().bursty_loss);
  EXPECT_NEAR(expected.rate, 0.05, 1e-12);
  EXPECT_NEAR(expected.mean_burst, 4.0, 1e-12);
  // Bursts inflate the standard error of the rate to about 0.13 %; about
  // 2,500 bursts of standard deviation 3.5 give 0.07 on their mean.
  EXPECT_NEAR(runs.rate, 0.05, 0.005);
  EXPECT_NEAR(runs.mean_burst, 4.0, 0.3);

  // The general chain: some loss in good, not all in bad.
  const GilbertElliott g{.p_good_to_bad = 0.02, .p_bad_to_good = 0.2, .p_loss_good = 0.01, .p_loss_bad = 0.6};
  LinkEmulator general(LinkProfile{.delay = 30ms, .bursty_loss = g, .seed = 8});
  const auto general_runs = loss_runs(lost_flags(run(general, 200'000, 20ms), 200'000));
  const auto general_expected = expected_runs(g);  // 6.36 %, 1.71 datagrams
  record("general_ge_loss", general_runs.rate);
  record("general_ge_mean_burst", general_runs.mean_burst);
  EXPECT_NEAR(g.average_loss(), general_expected.rate, 1e-12);
  EXPECT_NEAR(g.mean_burst_length(), general_expected.mean_burst, 1e-12);
  EXPECT_NEAR(general_runs.rate, general_expected.rate, 0.005);
  EXPECT_NEAR(general_runs.mean_burst, general_expected.mean_burst, 0.05 * general_expected.mean_burst);
}

TEST(LinkEmulator, AReorderedDatagramIsOvertakenByTheNextOne) {
  // Without jitter, 20 ms apart, 30 ms extra: datagram i comes after i+1
  // unless i+1 is held back too, so the share arriving late is p(1 − p).
  constexpr double p = 0.05;
  LinkEmulator link(LinkProfile::parse("delay=50ms,reorder=0.05,reorder_delay=30ms,seed=4"));
  const auto out = run(link, 100'000, 20ms);
  ASSERT_EQ(out.size(), 100'000u);
  std::size_t late = 0;
  std::uint64_t highest = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (i > 0 && out[i].index < highest) {
      ++late;
      EXPECT_EQ(out[i].due - out[i].sent, 80ms);
    }
    highest = std::max(highest, out[i].index);
  }
  const double reordered = static_cast<double>(link.statistics().reordered) / 100'000.0;
  const double late_share = static_cast<double>(late) / 100'000.0;
  record("reordered_share", reordered);
  record("late_share", late_share);
  EXPECT_NEAR(reordered, p, 0.003);  // standard error 0.07 %
  EXPECT_NEAR(late_share, p * (1.0 - p), 0.003);
}

TEST(LinkEmulator, DuplicatesArriveTwiceAtTheProfilesRateWithTheirOwnDelay) {
  LinkEmulator link(LinkProfile::parse("delay=40ms,jitter=5ms,duplicate=0.01,seed=6"));
  const auto out = run(link, 100'000, 20ms);
  std::map<std::uint64_t, std::vector<nanoseconds>> twice;
  std::vector<int> copies(100'000, 0);
  for (const auto& a : out) {
    if (++copies[a.index] == 2) twice[a.index] = {};
  }
  for (const auto& a : out) {
    if (copies[a.index] == 2) twice[a.index].push_back(a.due);
  }
  EXPECT_EQ(*std::max_element(copies.begin(), copies.end()), 2);
  const auto& s = link.statistics();
  EXPECT_EQ(twice.size(), s.duplicated);
  EXPECT_EQ(s.delivered, s.submitted + s.duplicated);
  const double share = static_cast<double>(s.duplicated) / 100'000.0;
  record("duplicated_share", share);
  EXPECT_NEAR(share, 0.01, 0.002);  // standard error 0.03 %
  std::size_t distinct = 0;
  for (const auto& [index, dues] : twice) distinct += dues[0] != dues[1] ? 1 : 0;
  EXPECT_GT(static_cast<double>(distinct), 0.99 * static_cast<double>(twice.size()));
}

TEST(LinkEmulator, TheSameSeedGivesTheSameDeliveriesAndAnotherSeedOthers) {
  const auto profile = LinkProfile::parse("geostationary,reorder=0.02,duplicate=0.01,seed=11");
  LinkEmulator a(profile);
  LinkEmulator b(profile);
  const auto out_a = run(a, 20'000, 20ms);
  EXPECT_EQ(out_a, run(b, 20'000, 20ms));
  EXPECT_EQ(a.statistics(), b.statistics());

  auto other = profile;
  other.seed = 12;
  LinkEmulator c(other);
  const auto out_c = run(c, 20'000, 20ms);
  EXPECT_NE(out_a, out_c);
  EXPECT_NE(a.statistics().lost, c.statistics().lost);
}

TEST(LinkEmulator, ChangingOneSettingLeavesTheOtherEffectsAsTheyWere) {
  LinkEmulator base(LinkProfile::parse("intercontinental,loss=0,seed=3"));
  LinkEmulator lossy(LinkProfile::parse("intercontinental,loss=0.2,seed=3"));
  LinkEmulator copying(LinkProfile::parse("intercontinental,loss=0,duplicate=0.05,seed=3"));
  std::vector<nanoseconds> delay(10'000);
  for (const auto& a : run(base, 10'000, 20ms)) delay[a.index] = a.due - a.sent;
  const auto kept = run(lossy, 10'000, 20ms);
  EXPECT_NEAR(static_cast<double>(kept.size()), 8'000.0, 200.0);
  for (const auto& a : kept) ASSERT_EQ(a.due - a.sent, delay[a.index]) << a.index;
  std::vector<int> matching(10'000, 0);
  for (const auto& a : run(copying, 10'000, 20ms)) matching[a.index] += a.due - a.sent == delay[a.index] ? 1 : 0;
  EXPECT_EQ(std::count(matching.begin(), matching.end(), 0), 0);  // every original kept its delay
}

// Pins the sequence itself: the sampling is written out from mt19937_64's
// bits, so these values hold with any standard library (a last-bit libm
// difference in log or cos vanishes when the delay is rounded to whole ns).
TEST(LinkEmulator, DeliveriesForAGivenSeedAreTheSameEverywhere) {
  LinkEmulator link(LinkProfile::parse("intercontinental,seed=7"));
  const auto out = run(link, 8, 20ms);
  std::string seen;
  for (const auto& a : out) seen += std::to_string(a.index) + "@" + std::to_string((a.due - a.sent).count()) + " ";
  // Datagram 1 is overtaken by 2, and 5 by 6 and 7: independent jitter of
  // σ = 30 ms reorders at 20 Hz by itself, without any reorder setting.
  EXPECT_EQ(seen, "0@135286640 2@141255017 1@177699592 3@151638640 4@146136959 6@134249233 7@141375606 5@206178356 ");
}

TEST(LinkEmulator, TheQueueBoundDropsAndCountsInsteadOfGrowing) {
  LinkEmulator link(LinkProfile{.delay = 10s});
  const std::array<std::byte, 100> buffer{};
  for (std::size_t i = 0; i < LinkEmulator::queue_limit + 100; ++i) link.submit(0s, buffer);
  EXPECT_EQ(link.in_flight(), LinkEmulator::queue_limit);
  EXPECT_EQ(link.statistics().dropped_queue_full, 100u);
  EXPECT_EQ(link.deliver_due(10s, [](std::span<const std::byte>) {}), LinkEmulator::queue_limit);
  EXPECT_EQ(link.in_flight(), 0u);
  link.submit(10s, buffer);  // slots came back
  EXPECT_EQ(link.in_flight(), 1u);
  EXPECT_EQ(link.statistics().dropped_queue_full, 100u);
}

TEST(LinkEmulator, CopiesTheDatagramAndKeepsItsLength) {
  LinkEmulator link(LinkProfile{.delay = 1ms});
  std::vector<std::byte> buffer(LinkEmulator::max_datagram_size);
  for (std::size_t i = 0; i < buffer.size(); ++i) buffer[i] = static_cast<std::byte>(i * 7);
  const auto original = buffer;
  link.submit(0ms, buffer);
  std::fill(buffer.begin(), buffer.end(), std::byte{0xFF});  // the caller reuses its buffer
  link.submit(0ms, std::span<const std::byte>{});
  buffer.push_back(std::byte{0});
  link.submit(0ms, buffer);  // one byte too long
  EXPECT_EQ(link.statistics().dropped_oversized, 1u);

  std::vector<std::vector<std::byte>> got;
  link.deliver_due(1ms, [&](std::span<const std::byte> bytes) { got.emplace_back(bytes.begin(), bytes.end()); });
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0], original);
  EXPECT_TRUE(got[1].empty());
}

TEST(LinkEmulator, NextDeliveryTimeTellsTheLoopWhenToWake) {
  LinkEmulator link(LinkProfile{.delay = 10ms});
  const std::array<std::byte, 4> buffer{};
  EXPECT_FALSE(link.next_delivery_time().has_value());
  link.submit(0ms, buffer);
  link.submit(1ms, buffer);
  EXPECT_EQ(link.next_delivery_time(), 10ms);
  EXPECT_EQ(link.deliver_due(9ms, [](std::span<const std::byte>) {}), 0u);
  EXPECT_EQ(link.deliver_due(10ms, [](std::span<const std::byte>) {}), 1u);
  EXPECT_EQ(link.next_delivery_time(), 11ms);

  // A relay that sends on what it receives (f calls submit): 100 hops of 10 ms.
  LinkEmulator relay(LinkProfile{.delay = 10ms});
  relay.submit(0ms, buffer);
  int hops = 0;
  nanoseconds last{0};
  while (const auto t = relay.next_delivery_time()) {
    relay.deliver_due(*t, [&](std::span<const std::byte> bytes, nanoseconds due) {
      last = due;
      if (++hops < 100) relay.submit(due, bytes);
    });
  }
  EXPECT_EQ(hops, 100);
  EXPECT_EQ(last, 1000ms);
}

TEST(LinkEmulator, InvalidProfilesAreRefusedAtConstruction) {
  try {
    LinkEmulator link(LinkProfile{.reorder_probability = 2.0});
    FAIL() << "accepted reorder probability 2";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'reorder'"), std::string::npos) << e.what();
  }
}

// Seeded sweep over random profiles and irregular send times: nothing arrives
// before it was sent, arrivals come in due-time order, every copy is counted.
TEST(LinkEmulator, RandomProfilesKeepTheInvariants) {
  std::mt19937_64 rng(99);
  const auto unit = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  std::vector<std::byte> buffer(LinkEmulator::max_datagram_size + 1);
  for (int trial = 0; trial < 100; ++trial) {
    LinkProfile p;
    p.delay = nanoseconds{static_cast<std::int64_t>(rng() % 200'000'000)};
    p.jitter_distribution = static_cast<JitterDistribution>(rng() % 3);
    if (p.jitter_distribution != JitterDistribution::none) {
      p.jitter = nanoseconds{static_cast<std::int64_t>(rng() % 100'000'000)};
    }
    if (p.jitter_distribution == JitterDistribution::pareto) p.jitter_tail_index = 2.1 + unit() * 5.0;
    if (rng() % 2 == 0) {
      p.bursty_loss = GilbertElliott{.p_good_to_bad = 0.001 + unit() * 0.3,
                                     .p_bad_to_good = 0.01 + unit() * 0.9,
                                     .p_loss_good = unit() * 0.05,
                                     .p_loss_bad = unit()};
    } else {
      p.loss_probability = unit() * 0.3;
    }
    p.reorder_probability = unit() * 0.2;
    p.reorder_delay = 1ms + nanoseconds{static_cast<std::int64_t>(rng() % 100'000'000)};
    p.duplicate_probability = unit() * 0.2;
    p.seed = rng();
    LinkEmulator link(p);

    std::vector<nanoseconds> sent;
    std::vector<int> copies;
    nanoseconds now{0};
    nanoseconds last_due = nanoseconds::min();
    bool ok = true;
    const auto receive = [&](std::span<const std::byte> bytes, nanoseconds due) {
      std::uint32_t index = 0;
      std::memcpy(&index, bytes.data(), sizeof index);
      ok = ok && due >= sent[index] && due >= last_due && due <= now && ++copies[index] <= 2;
      last_due = due;
    };
    for (std::uint32_t i = 0; i < 2'000; ++i) {
      now += nanoseconds{static_cast<std::int64_t>(rng() % 30'000'000)};  // 0 to 30 ms apart
      link.deliver_due(now, receive);
      const std::size_t size = i % 500 == 7 ? buffer.size() : 4 + rng() % 200;  // now and then oversized
      std::memcpy(buffer.data(), &i, sizeof i);
      sent.push_back(now);
      copies.push_back(0);
      link.submit(now, std::span<const std::byte>(buffer.data(), size));
    }
    now = nanoseconds::max();
    link.deliver_due(now, receive);
    ASSERT_TRUE(ok) << p.to_string();
    const auto& s = link.statistics();
    EXPECT_EQ(s.submitted - s.lost - s.dropped_oversized + s.duplicated, s.delivered + s.dropped_queue_full)
        << p.to_string();
    EXPECT_EQ(link.in_flight(), 0u);
  }
}

}  // namespace
}  // namespace leadtime::link
