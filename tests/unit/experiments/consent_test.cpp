#include "server/experiments/consent.hpp"

#include <gtest/gtest.h>

namespace leadtime::server::experiments {
namespace {

using namespace std::chrono;

// A fixed "today" so the verdicts do not depend on the day the test runs.
constexpr sys_days consent_today = sys_days{year{2026} / December / 24};

std::string date_verdict(std::string_view text) {
  return consent_date_refusal(text, consent_today).value_or("taken");
}

TEST(ConsentDate, TakesARealCalendarDateUpToTodayPlusOneDay) {
  EXPECT_EQ(date_verdict("2026-12-24"), "taken");
  EXPECT_EQ(date_verdict("2026-01-01"), "taken");
  EXPECT_EQ(date_verdict("1900-01-01"), "taken");
  // A subject a time zone ahead of UTC may be on the next day already.
  EXPECT_EQ(date_verdict("2026-12-25"), "taken");
  EXPECT_EQ(date_verdict("2026-12-26"),
            "is in the future: 2026-12-26 is after the server's date, 2026-12-24 (UTC), by more than a day");
  EXPECT_EQ(date_verdict("2027-01-01"),
            "is in the future: 2027-01-01 is after the server's date, 2026-12-24 (UTC), by more than a day");
}

TEST(ConsentDate, KnowsTheLengthOfEveryMonthAndTheLeapDays) {
  EXPECT_EQ(date_verdict("2026-02-30"), "is not a calendar date: 2026-02 has 28 days");
  EXPECT_EQ(date_verdict("2026-02-29"), "is not a calendar date: 2026-02 has 28 days");
  EXPECT_EQ(date_verdict("2024-02-29"), "taken");                                        // divisible by 4
  EXPECT_EQ(date_verdict("2000-02-29"), "taken");                                        // by 400
  EXPECT_EQ(date_verdict("1900-02-29"), "is not a calendar date: 1900-02 has 28 days");  // by 100, not 400
  EXPECT_EQ(date_verdict("2026-04-31"), "is not a calendar date: 2026-04 has 30 days");
  EXPECT_EQ(date_verdict("2026-12-31"),
            "is in the future: 2026-12-31 is after the server's date, 2026-12-24 (UTC), "
            "by more than a day");
  EXPECT_EQ(date_verdict("2026-11-31"), "is not a calendar date: 2026-11 has 30 days");
  EXPECT_EQ(date_verdict("2026-13-01"), "is not a calendar date: there is no month 13");
  EXPECT_EQ(date_verdict("2026-00-10"), "is not a calendar date: there is no month 0");
  EXPECT_EQ(date_verdict("2026-03-00"), "is not a calendar date: 2026-03 has 31 days");
  EXPECT_EQ(date_verdict("1899-12-31"), "is before 1900: not a consent date");
  // Every day of a leap year and of a common one, against a count of their days.
  for (const int y : {2023, 2024}) {
    int taken = 0;
    for (unsigned m = 1; m <= 12; ++m) {
      for (unsigned d = 1; d <= 31; ++d) {
        char text[16];
        std::snprintf(text, sizeof text, "%04d-%02u-%02u", y, m, d);
        if (!consent_date_refusal(text, consent_today)) ++taken;
      }
    }
    EXPECT_EQ(taken, y == 2024 ? 366 : 365) << y;
  }
}

TEST(ConsentDate, RefusesWordsAndOtherShapesShowingWhatCame) {
  EXPECT_EQ(date_verdict("yesterday"), "must be a date as YYYY-MM-DD, e.g. 2026-12-24 (not \"yesterday\")");
  EXPECT_EQ(date_verdict(""), "must be a date as YYYY-MM-DD, e.g. 2026-12-24 (not \"\")");
  EXPECT_EQ(date_verdict("2026-12-1"), "must be a date as YYYY-MM-DD, e.g. 2026-12-24 (not \"2026-12-1\")");
  EXPECT_EQ(date_verdict("24.12.2026"), "must be a date as YYYY-MM-DD, e.g. 2026-12-24 (not \"24.12.2026\")");
  EXPECT_EQ(date_verdict("2026/12/24"), "must be a date as YYYY-MM-DD, e.g. 2026-12-24 (not \"2026/12/24\")");
  EXPECT_EQ(date_verdict("2026-12-24T09:00:00Z"),
            "must be a date as YYYY-MM-DD, e.g. 2026-12-24 (not \"2026-12-24T09:00:00Z\")");
  EXPECT_EQ(date_verdict("+026-12-24"), "must be a date as YYYY-MM-DD, e.g. 2026-12-24 (not \"+026-12-24\")");
  EXPECT_EQ(date_verdict(" 026-12-24"), "must be a date as YYYY-MM-DD, e.g. 2026-12-24 (not \" 026-12-24\")");
  // Long text is cut to 40 characters in the reason.
  EXPECT_EQ(date_verdict(std::string(300, 'x')),
            "must be a date as YYYY-MM-DD, e.g. 2026-12-24 (not \"" + std::string(40, 'x') + "\")");
}

TEST(ConsentDate, TodayIsTheServerClocksUtcDate) {
  const sys_days before = floor<days>(system_clock::now());
  const sys_days today = utc_today();
  const sys_days after = floor<days>(system_clock::now());
  // The date of the clock read around it (one of the two across midnight).
  EXPECT_GE(today, before);
  EXPECT_LE(today, after);
  EXPECT_LE((after - before).count(), 1);
}

SubjectFields consented_fields() {
  SubjectFields f;
  f.answers.age = 30;
  f.answers.sex = Sex::undisclosed;
  f.identity = SubjectIdentity{"Ada Example", std::nullopt, "2026-12-01", std::nullopt};
  return f;
}

TEST(ConsentRule, ARegistrationOutsideAnAnonymousStudyBringsIdentityConsentAgeAndSex) {
  const auto verdict = [](const SubjectFields& f) { return subject_fields_refusal(f, false, true).value_or("taken"); };
  EXPECT_EQ(verdict(consented_fields()), "taken");
  SubjectFields f = consented_fields();
  f.identity.reset();
  EXPECT_EQ(verdict(f),
            "identity: field 'full_name' is required (who the subject is, kept apart from the data): the study's "
            "protocol is not anonymous");
  f = consented_fields();
  f.identity->full_name.reset();
  f.identity->contact = "ada@example.org";
  EXPECT_EQ(verdict(f),
            "identity: field 'full_name' is required (who the subject is, kept apart from the data): the study's "
            "protocol is not anonymous");
  f = consented_fields();
  f.identity->consent_given_at.reset();
  EXPECT_EQ(verdict(f),
            "identity: field 'consent_given_at' is required (the date the subject gave consent, YYYY-MM-DD): the "
            "study's protocol is not anonymous");
  f = consented_fields();
  f.answers.age.reset();
  EXPECT_EQ(verdict(f),
            "field 'age' is required (a whole number from 5 to 120): the study's protocol is not anonymous");
  f = consented_fields();
  f.answers.sex.reset();
  EXPECT_EQ(verdict(f),
            "field 'sex' is required (one of \"female\", \"male\", \"other\", \"undisclosed\"; \"undisclosed\" when "
            "not told): the study's protocol is not anonymous");
  // A change brings only what changes.
  EXPECT_FALSE(subject_fields_refusal(SubjectFields{}, false, false));
}

TEST(ConsentRule, AnAnonymousStudyAsksNothingAndKeepsNoNameOrContact) {
  EXPECT_FALSE(subject_fields_refusal(SubjectFields{}, true, true));
  SubjectFields consent_only;
  consent_only.identity = SubjectIdentity{std::nullopt, std::nullopt, "2026-12-01", "form v2"};
  EXPECT_FALSE(subject_fields_refusal(consent_only, true, true));
  for (const bool registering : {true, false}) {
    EXPECT_EQ(subject_fields_refusal(consented_fields(), true, registering),
              "identity: field 'full_name' is not kept: the study's protocol is anonymous");
    SubjectFields contact;
    contact.identity = SubjectIdentity{std::nullopt, "ada@example.org", std::nullopt, std::nullopt};
    EXPECT_EQ(subject_fields_refusal(contact, true, registering),
              "identity: field 'contact' is not kept: the study's protocol is anonymous");
  }
}

}  // namespace
}  // namespace leadtime::server::experiments
