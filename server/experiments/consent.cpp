#include "server/experiments/consent.hpp"

#include <array>
#include <cstdio>

namespace leadtime::server::experiments {
namespace {

using namespace std::chrono;

constexpr int earliest_year = 1900;

std::string date_text(year_month_day d) {
  std::array<char, 16> text{};
  std::snprintf(text.data(), text.size(), "%04d-%02u-%02u", static_cast<int>(d.year()),
                static_cast<unsigned>(d.month()), static_cast<unsigned>(d.day()));
  return text.data();
}

// The digits of text[from, from + n) as a number, or -1 when any is not a digit.
int digits(std::string_view text, std::size_t from, std::size_t n) {
  int value = 0;
  for (std::size_t i = from; i < from + n; ++i) {
    if (text[i] < '0' || text[i] > '9') return -1;
    value = value * 10 + (text[i] - '0');
  }
  return value;
}

}  // namespace

sys_days utc_today() {
  return floor<days>(system_clock::now());
}

std::optional<std::string> consent_date_refusal(std::string_view text, sys_days today) {
  const int y = text.size() == 10 ? digits(text, 0, 4) : -1;
  const int m = y >= 0 && text[4] == '-' ? digits(text, 5, 2) : -1;
  const int d = m >= 0 && text[7] == '-' ? digits(text, 8, 2) : -1;
  if (d < 0) {
    // Long text is cut short: the reason is read next to a form's field.
    const std::string shown(text.substr(0, 40));
    return "must be a date as YYYY-MM-DD, e.g. " + date_text(year_month_day{today}) + " (not \"" + shown + "\")";
  }
  const year_month_day date{year{y}, month{static_cast<unsigned>(m)}, day{static_cast<unsigned>(d)}};
  if (!date.month().ok()) return "is not a calendar date: there is no month " + std::to_string(m);
  if (!date.ok()) {
    const year_month_day_last last{date.year(), month_day_last{date.month()}};
    return "is not a calendar date: " + std::string(text.substr(0, 7)) + " has " +
           std::to_string(static_cast<unsigned>(last.day())) + " days";
  }
  if (y < earliest_year) return "is before " + std::to_string(earliest_year) + ": not a consent date";
  if (sys_days{date} > today + consent_date_tolerance) {
    return "is in the future: " + std::string(text) + " is after the server's date, " +
           date_text(year_month_day{today}) + " (UTC), by more than a day";
  }
  return std::nullopt;
}

std::optional<std::string> subject_fields_refusal(const SubjectFields& fields, bool anonymous, bool registering) {
  const std::optional<SubjectIdentity>& who = fields.identity;
  if (anonymous) {
    if (who && who->full_name) return "identity: field 'full_name' is not kept: the study's protocol is anonymous";
    if (who && who->contact) return "identity: field 'contact' is not kept: the study's protocol is anonymous";
    return std::nullopt;
  }
  if (!registering) return std::nullopt;
  constexpr const char* why = ": the study's protocol is not anonymous";
  if (!who || !who->full_name) {
    return std::string("identity: field 'full_name' is required (who the subject is, kept apart from the data)") + why;
  }
  if (!who->consent_given_at) {
    const std::string what = "the date the subject gave consent, YYYY-MM-DD";
    return "identity: field 'consent_given_at' is required (" + what + ")" + why;
  }
  if (!fields.answers.age) return std::string("field 'age' is required (a whole number from 5 to 120)") + why;
  if (!fields.answers.sex) {
    return "field 'sex' is required (one of " + quoted_names<Sex>() + "; \"undisclosed\" when not told)" + why;
  }
  return std::nullopt;
}

}  // namespace leadtime::server::experiments
