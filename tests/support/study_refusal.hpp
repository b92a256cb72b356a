#pragma once

// What the study data refuses, for tests: the message of the StudyError a
// call throws, its kind checked; a test failure (and "") when it throws none.

#include <gtest/gtest.h>

#include <string>

#include "server/experiments/study_error.hpp"

namespace leadtime::server::experiments {

template <typename F>
std::string study_refusal_of(F&& f, StudyError::Kind kind) {
  try {
    f();
  } catch (const StudyError& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "not refused";
  return "";
}

}  // namespace leadtime::server::experiments
