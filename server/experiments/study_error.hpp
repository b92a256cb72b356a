#pragma once

// A refusal of the study data: what a request asked for that does not exist,
// conflicts with what is there, or is malformed, or what cannot be written
// now (the database refuses writes: a full disk). The HTTP boundary answers
// it 404, 409, 400 or 503 with its message, which names what is wrong.

#include <cstdint>
#include <stdexcept>
#include <string>

namespace leadtime::server::experiments {

class StudyError : public std::runtime_error {
 public:
  enum class Kind : std::uint8_t { bad_request, not_found, conflict, unavailable };
  StudyError(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  [[nodiscard]] Kind kind() const noexcept { return kind_; }

 private:
  Kind kind_;
};

}  // namespace leadtime::server::experiments
