#pragma once

// What a study asks of a subject before it runs them (docs/experimenter.md,
// docs/protocols.md `anonymous`): unless its protocol is anonymous, who the
// subject is and the date they gave consent, and the answers the thesis
// reports every group of its subjects by — sex (§4.5, §4.6, §4.7) and age
// (§4.6, the one answer that went with catching, §4.6.1). The familiarity
// answers and handedness stay optional: no result of the thesis rests on them.
// An anonymous study keeps no name or contact at all.

#include <chrono>
#include <optional>
#include <string>
#include <string_view>

#include "server/experiments/study_model.hpp"

namespace leadtime::server::experiments {

// The latest consent date taken is the server's UTC date plus this: a
// subject in a time zone ahead of UTC may already be on the next day.
inline constexpr std::chrono::days consent_date_tolerance{1};

// The server clock's date in UTC.
[[nodiscard]] std::chrono::sys_days utc_today();

// Why `text` is not a consent date — "YYYY-MM-DD", a real calendar date
// from 1900 on and not after `today` (plus the tolerance) — or nothing when
// it is one. The reason reads after "field 'consent_given_at' ".
[[nodiscard]] std::optional<std::string> consent_date_refusal(std::string_view text, std::chrono::sys_days today);

// Why a subject's fields are not enough for its study, as a 400's whole
// message naming the field ("identity: field 'full_name' is required: …"),
// or nothing. `registering`: a new subject, which must bring what the study
// requires; a change only refuses what the study keeps none of.
[[nodiscard]] std::optional<std::string> subject_fields_refusal(const SubjectFields& fields, bool anonymous,
                                                                bool registering);

}  // namespace leadtime::server::experiments
