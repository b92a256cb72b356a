#include "shared/link/link_profile.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <vector>

#include "shared/core/error.hpp"

namespace leadtime::link {
namespace {

using std::chrono::nanoseconds;
using namespace std::chrono_literals;

constexpr std::array<std::string_view, 4> preset_list{"none", "lan", "intercontinental", "geostationary"};

std::string shown(double v) {
  std::array<char, 64> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);  // shortest form that reads back exactly
  return std::string(buf.data(), r.ptr);
}

// The largest unit that shows the value exactly, so parsing it back is lossless.
std::string shown(nanoseconds t) {
  const auto n = t.count();
  if (n == 0) return "0ms";
  if (n % 1'000'000'000 == 0) return std::to_string(n / 1'000'000'000) + "s";
  if (n % 1'000'000 == 0) return std::to_string(n / 1'000'000) + "ms";
  if (n % 1'000 == 0) return std::to_string(n / 1'000) + "us";
  return std::to_string(n) + "ns";
}

std::string known_list(std::span<const std::string_view> names) {
  std::string out;
  for (const auto n : names) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

enum class Syntax : std::uint8_t { flag, json };

// Names fields as the input spelled them: JSON times carry their unit (delay_ms).
class Context {
 public:
  Context(std::string where, Syntax syntax) : where_(std::move(where)), syntax_(syntax) {}

  [[nodiscard]] std::string key(std::string_view name, bool is_time = false) const {
    return std::string(name) + (is_time && syntax_ == Syntax::json ? "_ms" : "");
  }
  [[nodiscard]] std::string value(nanoseconds t) const {
    return syntax_ == Syntax::json ? shown(static_cast<double>(t.count()) / 1e6) : shown(t);
  }
  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    throw Error(where_ + "field '" + key + "' " + why);
  }
  [[noreturn]] void fail(const std::string& key, const std::string& why, std::string_view got) const {
    fail(key, why + ", got '" + std::string(got) + "'");
  }
  [[nodiscard]] const std::string& where() const noexcept { return where_; }

 private:
  std::string where_;
  Syntax syntax_;
};

void check_time(const Context& c, std::string_view name, nanoseconds t) {
  if (t < 0ns) c.fail(c.key(name, true), "must not be negative", c.value(t));
  if (t > LinkProfile::max_time) {
    c.fail(c.key(name, true), "must be at most " + c.value(LinkProfile::max_time), c.value(t));
  }
}

void check_probability(const Context& c, std::string_view name, double p) {
  if (!std::isfinite(p) || p < 0.0 || p > 1.0) c.fail(c.key(name), "must be a probability from 0 to 1", shown(p));
}

void check(const LinkProfile& p, const Context& c) {
  check_time(c, "delay", p.delay);
  check_time(c, "jitter", p.jitter);
  check_time(c, "reorder_delay", p.reorder_delay);
  if (p.jitter_distribution == JitterDistribution::none && p.jitter != 0ns) {
    c.fail(c.key("jitter", true), "must be 0 when jitter_dist is none", c.value(p.jitter));
  }
  const double tail = p.jitter_tail_index;
  if (!std::isfinite(tail) || tail <= 2.0 || tail > LinkProfile::max_jitter_tail_index) {
    c.fail("jitter_tail",
           "must be above 2 (else the Pareto jitter has no standard deviation) and at most " +
               shown(LinkProfile::max_jitter_tail_index),
           shown(tail));
  }
  if (p.jitter_distribution != JitterDistribution::pareto && tail != LinkProfile::default_jitter_tail_index) {
    c.fail("jitter_tail", "applies only to jitter_dist=pareto", shown(tail));
  }
  check_probability(c, "loss", p.loss_probability);
  if (p.bursty_loss) {
    const GilbertElliott& g = *p.bursty_loss;
    if (p.loss_probability != 0.0) {
      c.fail("loss", "must be 0 when Gilbert-Elliott loss (ge_*) is set", shown(p.loss_probability));
    }
    check_probability(c, "ge_good_to_bad", g.p_good_to_bad);
    check_probability(c, "ge_bad_to_good", g.p_bad_to_good);
    check_probability(c, "ge_loss_good", g.p_loss_good);
    check_probability(c, "ge_loss_bad", g.p_loss_bad);
    if (g.p_good_to_bad == 0.0) {
      c.fail("ge_good_to_bad", "must be above 0 for bursty loss (the chain would never enter the bad state)", "0");
    }
    if (g.p_bad_to_good == 0.0) {
      c.fail("ge_bad_to_good", "must be above 0 for bursty loss (the chain would never leave the bad state)", "0");
    }
  }
  check_probability(c, "reorder", p.reorder_probability);
  check_probability(c, "duplicate", p.duplicate_probability);
  if (p.reorder_probability > 0.0 && p.reorder_delay == 0ns) {
    c.fail(c.key("reorder_delay", true), "must be above 0 when reorder is above 0", c.value(p.reorder_delay));
  }
}

// What one spec sets; applied over the preset in a fixed order, so the result
// does not depend on the order of the keys.
struct Overrides {
  std::optional<std::string> preset;
  std::optional<nanoseconds> delay;
  std::optional<nanoseconds> jitter;
  std::optional<JitterDistribution> jitter_dist;
  std::optional<double> jitter_tail;
  std::optional<double> loss;
  std::optional<double> loss_burst;
  std::optional<double> ge_good_to_bad;
  std::optional<double> ge_bad_to_good;
  std::optional<double> ge_loss_good;
  std::optional<double> ge_loss_bad;
  std::optional<double> reorder;
  std::optional<nanoseconds> reorder_delay;
  std::optional<double> duplicate;
  std::optional<std::uint64_t> seed;

  [[nodiscard]] bool any_ge() const noexcept { return ge_good_to_bad || ge_bad_to_good || ge_loss_good || ge_loss_bad; }
};

// The keys both forms share; JSON spells the times with their unit (delay_ms).
struct TimeKey {
  std::string_view name;
  std::optional<nanoseconds> Overrides::*field;
};
struct NumberKey {
  std::string_view name;
  std::optional<double> Overrides::*field;
};
constexpr std::array<TimeKey, 3> time_keys{{
    {"delay", &Overrides::delay},
    {"jitter", &Overrides::jitter},
    {"reorder_delay", &Overrides::reorder_delay},
}};
constexpr std::array<NumberKey, 9> number_keys{{
    {"jitter_tail", &Overrides::jitter_tail},
    {"loss", &Overrides::loss},
    {"loss_burst", &Overrides::loss_burst},
    {"ge_good_to_bad", &Overrides::ge_good_to_bad},
    {"ge_bad_to_good", &Overrides::ge_bad_to_good},
    {"ge_loss_good", &Overrides::ge_loss_good},
    {"ge_loss_bad", &Overrides::ge_loss_bad},
    {"reorder", &Overrides::reorder},
    {"duplicate", &Overrides::duplicate},
}};

template <class Keys>
const typename Keys::value_type* find_key(const Keys& keys, std::string_view name) {
  const auto it = std::find_if(keys.begin(), keys.end(), [&](const auto& k) { return k.name == name; });
  return it == keys.end() ? nullptr : &*it;
}

[[noreturn]] void fail_unknown(const Context& c, const std::string& key, Syntax syntax) {
  std::string known = "preset";
  for (const auto& k : time_keys) known += ", " + std::string(k.name) + (syntax == Syntax::json ? "_ms" : "");
  known += ", jitter_dist";
  for (const auto& k : number_keys) known += ", " + std::string(k.name);
  throw Error(c.where() + "unknown field '" + key + "' (known: " + known + ", seed)");
}

GilbertElliott gilbert_for(const Context& c, double average_loss, double mean_burst_length) {
  if (!std::isfinite(average_loss) || average_loss <= 0.0 || average_loss >= 1.0) {
    c.fail("loss", "must be above 0 and below 1 for bursty loss", shown(average_loss));
  }
  // Bad-state runs are geometric with mean 1 / p_bad_to_good; the stationary
  // share of the bad state, p_gb / (p_gb + p_bg), is the loss rate.
  const double lowest = std::max(1.0, average_loss / (1.0 - average_loss));
  if (!std::isfinite(mean_burst_length) || mean_burst_length < lowest) {
    c.fail("loss_burst", "must be at least " + shown(lowest) + " datagrams for loss " + shown(average_loss),
           shown(mean_burst_length));
  }
  const double bad_to_good = 1.0 / mean_burst_length;
  const double good_to_bad = std::min(1.0, average_loss * bad_to_good / (1.0 - average_loss));
  return GilbertElliott{
      .p_good_to_bad = good_to_bad, .p_bad_to_good = bad_to_good, .p_loss_good = 0.0, .p_loss_bad = 1.0};
}

LinkProfile preset_or_fail(const Context& c, std::string_view name) {
  if (name == "none") return LinkProfile{};
  if (name == "lan") {
    return LinkProfile{.delay = 10ms, .jitter = 2ms, .jitter_distribution = JitterDistribution::normal};
  }
  if (name == "intercontinental") {
    return LinkProfile{
        .delay = 150ms, .jitter = 30ms, .jitter_distribution = JitterDistribution::normal, .loss_probability = 0.02};
  }
  if (name == "geostationary") {
    return LinkProfile{.delay = 550ms,
                       .jitter = 50ms,
                       .jitter_distribution = JitterDistribution::normal,
                       .bursty_loss = gilbert_for(c, 0.05, 4.0)};
  }
  c.fail("preset", "must be one of " + known_list(preset_list), name);
}

LinkProfile apply(const Overrides& o, const Context& c) {
  LinkProfile p = o.preset ? preset_or_fail(c, *o.preset) : LinkProfile{};
  if (o.delay) p.delay = *o.delay;
  if (o.jitter_dist) {
    p.jitter_distribution = *o.jitter_dist;
    if (*o.jitter_dist == JitterDistribution::none) p.jitter = 0ns;
    if (*o.jitter_dist != JitterDistribution::pareto) p.jitter_tail_index = LinkProfile::default_jitter_tail_index;
  }
  if (o.jitter) {
    if (*o.jitter != 0ns && o.jitter_dist == JitterDistribution::none) {
      c.fail(c.key("jitter", true), "must be 0 when jitter_dist is none", c.value(*o.jitter));
    }
    p.jitter = *o.jitter;
    // "jitter=5ms" alone on a profile without jitter means the usual kind.
    if (p.jitter != 0ns && p.jitter_distribution == JitterDistribution::none) {
      p.jitter_distribution = JitterDistribution::normal;
    }
  }
  if (o.jitter_tail) p.jitter_tail_index = *o.jitter_tail;

  if (o.loss_burst && !o.loss) {
    c.fail("loss_burst", "needs loss (the average loss rate) beside it", shown(*o.loss_burst));
  }
  if (o.loss && o.any_ge()) {
    c.fail("loss", "cannot be combined with ge_* keys: they are two loss models, give one", shown(*o.loss));
  }
  if (o.loss) {
    if (o.loss_burst) {
      p.bursty_loss = gilbert_for(c, *o.loss, *o.loss_burst);
      p.loss_probability = 0.0;
    } else {
      p.loss_probability = *o.loss;
      p.bursty_loss.reset();
    }
  }
  if (o.any_ge()) {
    GilbertElliott g = p.bursty_loss.value_or(GilbertElliott{});
    if (o.ge_good_to_bad) g.p_good_to_bad = *o.ge_good_to_bad;
    if (o.ge_bad_to_good) g.p_bad_to_good = *o.ge_bad_to_good;
    if (o.ge_loss_good) g.p_loss_good = *o.ge_loss_good;
    if (o.ge_loss_bad) g.p_loss_bad = *o.ge_loss_bad;
    p.bursty_loss = g;
    p.loss_probability = 0.0;
  }
  if (o.reorder) p.reorder_probability = *o.reorder;
  if (o.reorder_delay) p.reorder_delay = *o.reorder_delay;
  if (o.duplicate) p.duplicate_probability = *o.duplicate;
  if (o.seed) p.seed = *o.seed;
  check(p, c);
  return p;
}

std::optional<JitterDistribution> distribution_named(std::string_view s) {
  if (s == "none") return JitterDistribution::none;
  if (s == "normal") return JitterDistribution::normal;
  if (s == "pareto") return JitterDistribution::pareto;
  return std::nullopt;
}

JitterDistribution distribution_or_fail(const Context& c, std::string_view s) {
  const auto d = distribution_named(s);
  if (!d) c.fail("jitter_dist", "must be one of none, normal, pareto", s);
  return *d;
}

// ---- flag form -------------------------------------------------------------

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  return s;
}

std::optional<double> number_in(std::string_view s) {
  double v = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc{} || r.ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

double flag_number(const Context& c, const std::string& key, std::string_view raw) {
  const auto v = number_in(raw);
  if (!v) c.fail(key, "must be a number", raw);
  return *v;
}

nanoseconds flag_time(const Context& c, const std::string& key, std::string_view raw) {
  struct Unit {
    std::string_view suffix;
    double ns;
  };
  // Two-letter suffixes first, so "ms" is not read as "m" + "s".
  static constexpr std::array<Unit, 4> units{{{"ns", 1.0}, {"us", 1e3}, {"ms", 1e6}, {"s", 1e9}}};
  for (const auto& u : units) {
    if (!raw.ends_with(u.suffix)) continue;
    const auto v = number_in(raw.substr(0, raw.size() - u.suffix.size()));
    if (!v) break;
    const double ns = *v * u.ns;
    // Refuse before converting: a huge value would not fit in nanoseconds.
    if (ns > static_cast<double>(LinkProfile::max_time.count())) {
      c.fail(key, "must be at most " + shown(LinkProfile::max_time), raw);
    }
    if (ns < 0.0) c.fail(key, "must not be negative", raw);
    return nanoseconds{std::llround(ns)};
  }
  c.fail(key, "must be a time with a unit (ns, us, ms or s), e.g. 150ms", raw);
}

std::uint64_t flag_seed(const Context& c, std::string_view raw) {
  std::uint64_t v = 0;
  const auto r = std::from_chars(raw.data(), raw.data() + raw.size(), v);
  if (r.ec != std::errc{} || r.ptr != raw.data() + raw.size()) {
    c.fail("seed", "must be a whole number from 0 to " + std::to_string(std::numeric_limits<std::uint64_t>::max()),
           raw);
  }
  return v;
}

void set_once(const Context& c, std::vector<std::string>& seen, const std::string& key) {
  for (const auto& s : seen) {
    if (s == key) c.fail(key, "is given twice");
  }
  seen.push_back(key);
}

Overrides flag_overrides(std::string_view spec, const Context& c) {
  Overrides o;
  std::vector<std::string> seen;
  bool first = true;
  while (true) {
    const auto comma = spec.find(',');
    const std::string_view item = trimmed(spec.substr(0, comma));
    if (item.empty()) throw Error(c.where() + "empty item; give a preset and/or key=value items separated by ','");
    const auto eq = item.find('=');
    std::string key(trimmed(item.substr(0, eq)));
    const std::string_view raw = eq == std::string_view::npos ? item : trimmed(item.substr(eq + 1));
    if (eq == std::string_view::npos) {
      // A bare word names the preset the remaining items override.
      if (!first) c.fail(key, "is not key=value (a preset name may only come first)");
      key = "preset";
    }
    first = false;
    set_once(c, seen, key);

    if (key == "preset") {
      o.preset = std::string(raw);
    } else if (key == "jitter_dist") {
      o.jitter_dist = distribution_or_fail(c, raw);
    } else if (key == "seed") {
      o.seed = flag_seed(c, raw);
    } else if (const auto* t = find_key(time_keys, key)) {
      o.*(t->field) = flag_time(c, key, raw);
    } else if (const auto* n = find_key(number_keys, key)) {
      o.*(n->field) = flag_number(c, key, raw);
    } else {
      fail_unknown(c, key, Syntax::flag);
    }

    if (comma == std::string_view::npos) break;
    spec.remove_prefix(comma + 1);
  }
  return o;
}

// ---- JSON form -------------------------------------------------------------

double json_number(const Context& c, const std::string& key, const nlohmann::json& v) {
  if (!v.is_number() || !std::isfinite(v.get<double>())) c.fail(key, "must be a number", v.dump());
  return v.get<double>();
}

nanoseconds json_time(const Context& c, const std::string& key, const nlohmann::json& v) {
  if (!v.is_number() || !std::isfinite(v.get<double>())) c.fail(key, "must be a number of milliseconds", v.dump());
  const double ns = v.get<double>() * 1e6;
  // Refuse before converting: a huge value would not fit in nanoseconds.
  if (ns > static_cast<double>(LinkProfile::max_time.count())) {
    c.fail(key, "must be at most " + c.value(LinkProfile::max_time), v.dump());
  }
  if (ns < 0.0) c.fail(key, "must not be negative", v.dump());
  return nanoseconds{std::llround(ns)};
}

std::string json_text(const Context& c, const std::string& key, const nlohmann::json& v) {
  if (!v.is_string()) c.fail(key, "must be a string", v.dump());
  return v.get<std::string>();
}

Overrides json_overrides(const nlohmann::json& object, const Context& c) {
  Overrides o;
  for (const auto& [key, v] : object.items()) {
    const std::string_view name(key);
    if (key == "preset") {
      o.preset = json_text(c, key, v);
    } else if (key == "jitter_dist") {
      o.jitter_dist = distribution_or_fail(c, json_text(c, key, v));
    } else if (key == "seed") {
      if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<long long>() >= 0)) {
        c.fail(key, "must be a whole number from 0 to " + std::to_string(std::numeric_limits<std::uint64_t>::max()),
               v.dump());
      }
      o.seed = v.get<std::uint64_t>();
    } else if (const auto* t = name.ends_with("_ms") ? find_key(time_keys, name.substr(0, name.size() - 3)) : nullptr) {
      o.*(t->field) = json_time(c, key, v);
    } else if (const auto* n = find_key(number_keys, name)) {
      o.*(n->field) = json_number(c, key, v);
    } else {
      fail_unknown(c, key, Syntax::json);
    }
  }
  return o;
}

}  // namespace

std::string_view to_string(JitterDistribution d) noexcept {
  switch (d) {
    case JitterDistribution::none:
      return "none";
    case JitterDistribution::normal:
      return "normal";
    case JitterDistribution::pareto:
      return "pareto";
  }
  return "none";
}

GilbertElliott GilbertElliott::from_average_loss(double average_loss, double mean_burst_length) {
  return gilbert_for(Context("link emulation: ", Syntax::flag), average_loss, mean_burst_length);
}

double GilbertElliott::average_loss() const noexcept {
  const double sum = p_good_to_bad + p_bad_to_good;
  if (sum == 0.0) return p_loss_good;  // the chain never leaves the good state it starts in
  const double bad = p_good_to_bad / sum;
  return (1.0 - bad) * p_loss_good + bad * p_loss_bad;
}

double GilbertElliott::mean_burst_length() const noexcept {
  const double sum = p_good_to_bad + p_bad_to_good;
  const double bad = sum == 0.0 ? 0.0 : p_good_to_bad / sum;
  const double good = 1.0 - bad;
  const double lost = good * p_loss_good + bad * p_loss_bad;
  if (lost == 0.0) return 0.0;
  // A burst ends where a loss is followed by a kept datagram.
  const double kept_after_good = (1.0 - p_good_to_bad) * (1.0 - p_loss_good) + p_good_to_bad * (1.0 - p_loss_bad);
  const double kept_after_bad = p_bad_to_good * (1.0 - p_loss_good) + (1.0 - p_bad_to_good) * (1.0 - p_loss_bad);
  const double ends = good * p_loss_good * kept_after_good + bad * p_loss_bad * kept_after_bad;
  return ends == 0.0 ? std::numeric_limits<double>::infinity() : lost / ends;
}

LinkProfile LinkProfile::preset(std::string_view name) {
  return preset_or_fail(Context("link emulation: ", Syntax::flag), name);
}

std::span<const std::string_view> LinkProfile::preset_names() noexcept {
  return preset_list;
}

LinkProfile LinkProfile::parse(std::string_view spec) {
  const Context c("link emulation '" + std::string(spec) + "': ", Syntax::flag);
  if (trimmed(spec).empty()) {
    throw Error(c.where() + "empty; give a preset (" + known_list(preset_list) + ") and/or key=value items");
  }
  return apply(flag_overrides(spec, c), c);
}

LinkProfile LinkProfile::from_json(const nlohmann::json& value, std::string_view where) {
  if (value.is_string()) {
    try {
      return parse(value.get_ref<const std::string&>());
    } catch (const Error& e) {
      throw Error(std::string(where) + e.what());
    }
  }
  const std::string prefix = where.empty() ? std::string("link emulation: ") : std::string(where);
  const Context c(prefix, Syntax::json);
  if (!value.is_object()) throw Error(prefix + "expected a JSON object or a string such as \"lan,seed=3\"");
  return apply(json_overrides(value, c), c);
}

void LinkProfile::validate() const {
  check(*this, Context("link profile: ", Syntax::flag));
}

std::string LinkProfile::to_string() const {
  std::string s = "delay=" + shown(delay);
  if (jitter_distribution != JitterDistribution::none || jitter != 0ns) s += ",jitter=" + shown(jitter);
  if (jitter_distribution != JitterDistribution::none) {
    s += ",jitter_dist=" + std::string(link::to_string(jitter_distribution));
  }
  if (jitter_tail_index != default_jitter_tail_index) s += ",jitter_tail=" + shown(jitter_tail_index);
  if (bursty_loss) {
    s += ",ge_good_to_bad=" + shown(bursty_loss->p_good_to_bad) +
         ",ge_bad_to_good=" + shown(bursty_loss->p_bad_to_good) + ",ge_loss_good=" + shown(bursty_loss->p_loss_good) +
         ",ge_loss_bad=" + shown(bursty_loss->p_loss_bad);
  }
  if (loss_probability != 0.0) s += ",loss=" + shown(loss_probability);
  if (reorder_probability != 0.0) s += ",reorder=" + shown(reorder_probability);
  if (reorder_delay != LinkProfile{}.reorder_delay) s += ",reorder_delay=" + shown(reorder_delay);
  if (duplicate_probability != 0.0) s += ",duplicate=" + shown(duplicate_probability);
  s += ",seed=" + std::to_string(seed);
  return s;
}

}  // namespace leadtime::link
