#include "shared/link/link_profile.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "shared/core/error.hpp"

namespace leadtime::link {
namespace {

using namespace std::chrono_literals;

// The message of the Error that `f` throws; fails the test if it throws none.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no leadtime::Error thrown";
  return {};
}

std::string parse_error(const std::string& spec) {
  return error_of([&] { (void)LinkProfile::parse(spec); });
}

std::string json_error(const nlohmann::json& j) {
  return error_of([&] { (void)LinkProfile::from_json(j, "config 'x.json': link_emulation.to_agent: "); });
}

TEST(LinkProfile, PresetsHaveTheAdvertisedNumbers) {
  EXPECT_EQ(LinkProfile::preset("none"), LinkProfile{});

  const auto lan = LinkProfile::preset("lan");
  EXPECT_EQ(lan.delay, 10ms);
  EXPECT_EQ(lan.jitter, 2ms);
  EXPECT_EQ(lan.jitter_distribution, JitterDistribution::normal);
  EXPECT_EQ(lan.loss_probability, 0.0);
  EXPECT_FALSE(lan.bursty_loss.has_value());

  const auto ic = LinkProfile::preset("intercontinental");
  EXPECT_EQ(ic.delay, 150ms);
  EXPECT_EQ(ic.jitter, 30ms);
  EXPECT_EQ(ic.jitter_distribution, JitterDistribution::normal);
  EXPECT_DOUBLE_EQ(ic.loss_probability, 0.02);

  const auto geo = LinkProfile::preset("geostationary");
  EXPECT_EQ(geo.delay, 550ms);
  EXPECT_EQ(geo.jitter, 50ms);
  ASSERT_TRUE(geo.bursty_loss.has_value());
  const GilbertElliott& g = *geo.bursty_loss;
  // Stationary share of the bad state π_B = p_gb / (p_gb + p_bg); with nothing
  // lost in good and everything in bad that is the loss rate. Bad runs are
  // geometric with mean 1 / p_bg, and each bad run is one burst.
  EXPECT_EQ(g.p_loss_good, 0.0);
  EXPECT_EQ(g.p_loss_bad, 1.0);
  EXPECT_NEAR(g.p_good_to_bad / (g.p_good_to_bad + g.p_bad_to_good), 0.05, 1e-12);
  EXPECT_NEAR(1.0 / g.p_bad_to_good, 4.0, 1e-12);
  EXPECT_NEAR(g.average_loss(), 0.05, 1e-12);
  EXPECT_NEAR(g.mean_burst_length(), 4.0, 1e-12);
}

TEST(LinkProfile, PresetsParseAndRoundTripThroughToString) {
  ASSERT_EQ(LinkProfile::preset_names().size(), 4u);
  for (const auto name : LinkProfile::preset_names()) {
    const auto p = LinkProfile::parse(std::string(name));
    EXPECT_EQ(p, LinkProfile::preset(name)) << name;
    EXPECT_EQ(LinkProfile::parse(p.to_string()), p) << name << " → " << p.to_string();
  }
  EXPECT_EQ(LinkProfile::preset("intercontinental").to_string(),
            "delay=150ms,jitter=30ms,jitter_dist=normal,loss=0.02,seed=1");
  EXPECT_EQ(LinkProfile{}.to_string(), "delay=0ms,seed=1");
}

TEST(LinkProfile, ParsesTheCompactFlagFormWithUnits) {
  const auto p =
      LinkProfile::parse("delay=150ms,jitter=30ms,jitter_dist=normal,loss=0.02,reorder=0.01,duplicate=0.001,seed=7");
  EXPECT_EQ(p.delay, 150ms);
  EXPECT_EQ(p.jitter, 30ms);
  EXPECT_EQ(p.jitter_distribution, JitterDistribution::normal);
  EXPECT_DOUBLE_EQ(p.loss_probability, 0.02);
  EXPECT_DOUBLE_EQ(p.reorder_probability, 0.01);
  EXPECT_DOUBLE_EQ(p.duplicate_probability, 0.001);
  EXPECT_EQ(p.seed, 7u);
  EXPECT_EQ(LinkProfile::parse(p.to_string()), p);

  EXPECT_EQ(LinkProfile::parse("delay=1.5s").delay, 1500ms);
  EXPECT_EQ(LinkProfile::parse("delay=250us").delay, 250us);
  EXPECT_EQ(LinkProfile::parse("delay=1.000000001s").delay, 1'000'000'001ns);
  EXPECT_EQ(LinkProfile::parse(" delay = 20ms , seed = 3 ").delay, 20ms);
  // jitter alone means normal jitter.
  EXPECT_EQ(LinkProfile::parse("delay=20ms,jitter=5ms").jitter_distribution, JitterDistribution::normal);
}

TEST(LinkProfile, APresetFirstIsOverriddenByTheItemsAfterIt) {
  auto geo_seeded = LinkProfile::preset("geostationary");
  geo_seeded.seed = 3;
  EXPECT_EQ(LinkProfile::parse("geostationary,seed=3"), geo_seeded);

  // loss= replaces the preset's bursty model by independent loss.
  const auto independent = LinkProfile::parse("geostationary,loss=0.01");
  EXPECT_FALSE(independent.bursty_loss.has_value());
  EXPECT_DOUBLE_EQ(independent.loss_probability, 0.01);

  // ge_* edits the preset's chain.
  const auto edited = LinkProfile::parse("geostationary,ge_loss_bad=0.5");
  ASSERT_TRUE(edited.bursty_loss.has_value());
  EXPECT_EQ(edited.bursty_loss->p_loss_bad, 0.5);
  EXPECT_EQ(edited.bursty_loss->p_bad_to_good, 0.25);

  const auto heavy = LinkProfile::parse("lan,jitter_dist=pareto,jitter_tail=4");
  EXPECT_EQ(heavy.jitter_distribution, JitterDistribution::pareto);
  EXPECT_EQ(heavy.jitter, 2ms);
  EXPECT_EQ(heavy.jitter_tail_index, 4.0);

  const auto still = LinkProfile::parse("lan,jitter_dist=none");
  EXPECT_EQ(still.jitter, 0ns);
  EXPECT_EQ(still.delay, 10ms);

  EXPECT_EQ(LinkProfile::parse("preset=lan,seed=9").delay, 10ms);
}

TEST(LinkProfile, LossWithABurstLengthIsTheGilbertChainOfThatRateAndLength) {
  const auto p = LinkProfile::parse("delay=550ms,jitter=50ms,loss=0.05,loss_burst=4");
  EXPECT_EQ(p.bursty_loss, LinkProfile::preset("geostationary").bursty_loss);
  EXPECT_EQ(p.loss_probability, 0.0);
  EXPECT_EQ(LinkProfile::parse(p.to_string()), p);
}

TEST(LinkProfile, ParseErrorsNameTheFieldAndTheValue) {
  auto e = parse_error("delay=-5ms");
  EXPECT_NE(e.find("'delay'"), std::string::npos) << e;
  EXPECT_NE(e.find("-5ms"), std::string::npos) << e;
  EXPECT_NE(e.find("negative"), std::string::npos) << e;

  e = parse_error("loss=1.5");
  EXPECT_NE(e.find("'loss'"), std::string::npos) << e;
  EXPECT_NE(e.find("1.5"), std::string::npos) << e;

  e = parse_error("lan,bandwidth=1");
  EXPECT_NE(e.find("unknown field 'bandwidth'"), std::string::npos) << e;

  e = parse_error("moon");
  EXPECT_NE(e.find("'preset'"), std::string::npos) << e;
  EXPECT_NE(e.find("'moon'"), std::string::npos) << e;
  EXPECT_NE(e.find("geostationary"), std::string::npos) << e;  // lists what is known

  e = parse_error("jitter=3ms,jitter_dist=cauchy");
  EXPECT_NE(e.find("'jitter_dist'"), std::string::npos) << e;
  EXPECT_NE(e.find("'cauchy'"), std::string::npos) << e;

  e = parse_error("delay=150");
  EXPECT_NE(e.find("'delay'"), std::string::npos) << e;
  EXPECT_NE(e.find("unit"), std::string::npos) << e;

  e = parse_error("delay=90s");
  EXPECT_NE(e.find("at most 60s"), std::string::npos) << e;

  e = parse_error("jitter=-1ms");
  EXPECT_NE(e.find("'jitter'"), std::string::npos) << e;

  e = parse_error("reorder=-0.1");
  EXPECT_NE(e.find("'reorder'"), std::string::npos) << e;

  e = parse_error("duplicate=nan");
  EXPECT_NE(e.find("'duplicate'"), std::string::npos) << e;

  e = parse_error("seed=-1");
  EXPECT_NE(e.find("'seed'"), std::string::npos) << e;

  e = parse_error("delay=1ms,delay=2ms");
  EXPECT_NE(e.find("'delay' is given twice"), std::string::npos) << e;

  e = parse_error("delay=1ms,lan");
  EXPECT_NE(e.find("'lan'"), std::string::npos) << e;

  EXPECT_NE(parse_error("").find("empty"), std::string::npos);
  EXPECT_NE(parse_error("lan,,seed=1").find("empty item"), std::string::npos);
  // The whole spec is quoted, so a long command line shows which flag it was.
  EXPECT_NE(parse_error("loss=1.5").find("link emulation 'loss=1.5'"), std::string::npos);
}

TEST(LinkProfile, ImpossibleCombinationsAreRefusedWithTheFieldNamed) {
  auto e = parse_error("ge_good_to_bad=0,ge_bad_to_good=0.25");
  EXPECT_NE(e.find("'ge_good_to_bad'"), std::string::npos) << e;
  e = parse_error("ge_good_to_bad=0.01");  // ge_bad_to_good left at 0
  EXPECT_NE(e.find("'ge_bad_to_good'"), std::string::npos) << e;
  e = parse_error("ge_good_to_bad=0.01,ge_bad_to_good=0.2,ge_loss_bad=2");
  EXPECT_NE(e.find("'ge_loss_bad'"), std::string::npos) << e;
  e = parse_error("loss=0.02,ge_bad_to_good=0.3");
  EXPECT_NE(e.find("'loss'"), std::string::npos) << e;
  e = parse_error("loss_burst=4");
  EXPECT_NE(e.find("'loss_burst'"), std::string::npos) << e;
  e = parse_error("loss=0,loss_burst=4");
  EXPECT_NE(e.find("'loss'"), std::string::npos) << e;
  e = parse_error("loss=0.05,loss_burst=0.5");
  EXPECT_NE(e.find("'loss_burst'"), std::string::npos) << e;
  e = parse_error("jitter=5ms,jitter_dist=none");
  EXPECT_NE(e.find("'jitter'"), std::string::npos) << e;
  e = parse_error("jitter=5ms,jitter_dist=pareto,jitter_tail=2");
  EXPECT_NE(e.find("'jitter_tail'"), std::string::npos) << e;
  e = parse_error("jitter=5ms,jitter_tail=4");  // normal jitter has no tail index
  EXPECT_NE(e.find("'jitter_tail'"), std::string::npos) << e;
  e = parse_error("reorder=0.1,reorder_delay=0ms");
  EXPECT_NE(e.find("'reorder_delay'"), std::string::npos) << e;

  // Profiles built in code are checked the same way.
  e = error_of([] { LinkProfile{.loss_probability = 1.5}.validate(); });
  EXPECT_NE(e.find("'loss'"), std::string::npos) << e;
  e = error_of([] { LinkProfile{.delay = -1ms}.validate(); });
  EXPECT_NE(e.find("'delay'"), std::string::npos) << e;
}

TEST(LinkProfile, ReadsAJsonObjectWithTheSameKeys) {
  const auto j = nlohmann::json::parse(R"({
    "delay_ms": 150, "jitter_ms": 30, "jitter_dist": "normal", "loss": 0.02,
    "reorder": 0.01, "reorder_delay_ms": 80.5, "duplicate": 0.001, "seed": 7
  })");
  auto expected =
      LinkProfile::parse("delay=150ms,jitter=30ms,jitter_dist=normal,loss=0.02,reorder=0.01,duplicate=0.001,seed=7");
  expected.reorder_delay = 80'500us;
  EXPECT_EQ(LinkProfile::from_json(j), expected);

  const auto geo = nlohmann::json::parse(R"({"preset": "geostationary", "seed": 18446744073709551615})");
  auto geo_expected = LinkProfile::preset("geostationary");
  geo_expected.seed = 18446744073709551615ULL;
  EXPECT_EQ(LinkProfile::from_json(geo), geo_expected);

  const auto bursty = nlohmann::json::parse(R"({"loss": 0.05, "loss_burst": 4})");
  EXPECT_EQ(LinkProfile::from_json(bursty).bursty_loss, LinkProfile::preset("geostationary").bursty_loss);

  // A string is the flag form, so one config key can take either.
  EXPECT_EQ(LinkProfile::from_json(nlohmann::json("lan,seed=4")), LinkProfile::parse("lan,seed=4"));
}

TEST(LinkProfile, JsonErrorsNameTheFieldAndWhereItWas) {
  auto e = json_error(nlohmann::json::parse(R"({"delay_ms": -5})"));
  EXPECT_NE(e.find("config 'x.json': link_emulation.to_agent: "), std::string::npos) << e;
  EXPECT_NE(e.find("'delay_ms'"), std::string::npos) << e;
  EXPECT_NE(e.find("'-5'"), std::string::npos) << e;

  e = json_error(nlohmann::json::parse(R"({"loss": 1.5})"));
  EXPECT_NE(e.find("'loss'"), std::string::npos) << e;
  EXPECT_NE(e.find("1.5"), std::string::npos) << e;

  e = json_error(nlohmann::json::parse(R"({"delay": 150})"));  // times carry _ms in JSON
  EXPECT_NE(e.find("unknown field 'delay'"), std::string::npos) << e;

  e = json_error(nlohmann::json::parse(R"({"preset": "moon"})"));
  EXPECT_NE(e.find("'moon'"), std::string::npos) << e;

  e = json_error(nlohmann::json::parse(R"({"delay_ms": "150ms"})"));
  EXPECT_NE(e.find("'delay_ms' must be a number"), std::string::npos) << e;

  e = json_error(nlohmann::json::parse(R"({"seed": 1.5})"));
  EXPECT_NE(e.find("'seed'"), std::string::npos) << e;

  e = json_error(nlohmann::json::parse(R"({"jitter_ms": 5, "jitter_dist": "none"})"));
  EXPECT_NE(e.find("'jitter_ms'"), std::string::npos) << e;

  e = json_error(nlohmann::json("loss=2"));
  EXPECT_NE(e.find("config 'x.json'"), std::string::npos) << e;
  EXPECT_NE(e.find("'loss'"), std::string::npos) << e;

  e = json_error(nlohmann::json::array());
  EXPECT_NE(e.find("object"), std::string::npos) << e;
}

// Seeded sweep over valid profiles: to_string() must read back as the same profile.
TEST(LinkProfile, RandomValidProfilesRoundTripThroughToString) {
  std::mt19937_64 rng(20261212);
  const auto unit = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  const auto time = [&] { return std::chrono::nanoseconds{static_cast<std::int64_t>(rng() % 60'000'000'001ULL)}; };
  for (int i = 0; i < 2000; ++i) {
    LinkProfile p;
    p.delay = time();
    p.jitter_distribution = static_cast<JitterDistribution>(rng() % 3);
    if (p.jitter_distribution != JitterDistribution::none) p.jitter = time();
    if (p.jitter_distribution == JitterDistribution::pareto) p.jitter_tail_index = 2.0 + 1e-9 + unit() * 20.0;
    if (rng() % 2 == 0) {
      p.bursty_loss = GilbertElliott{.p_good_to_bad = 1e-6 + unit() * 0.5,
                                     .p_bad_to_good = 1e-6 + unit() * 0.9,
                                     .p_loss_good = unit() * 0.1,
                                     .p_loss_bad = unit()};
    } else {
      p.loss_probability = unit();
    }
    p.reorder_probability = rng() % 2 == 0 ? 0.0 : unit();
    p.reorder_delay = 1ns + time() / 2;
    p.duplicate_probability = rng() % 2 == 0 ? 0.0 : unit();
    p.seed = rng();
    ASSERT_NO_THROW(p.validate()) << p.to_string();
    ASSERT_EQ(LinkProfile::parse(p.to_string()), p) << p.to_string();
  }
}

}  // namespace
}  // namespace leadtime::link
