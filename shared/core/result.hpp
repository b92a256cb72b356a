#pragma once

// What became of a request that may be refused (a session's admissions and
// verdicts: an operator input, a console, a bridge, a throw): the value when
// it was taken, or why not — a reason the caller maps onto its protocol (an
// HTTP status, a WebSocket close code, a counter) and a message for the user.
// For set-up and configuration code, not the hot loops: a refusal carries a
// std::string.

#include <string>
#include <utility>
#include <variant>

namespace leadtime {

// Taken, with nothing to say: Result<Reason>.
struct Taken {};

template <typename Reason>
struct Refusal {
  Reason reason;
  std::string message;
};

template <typename Reason, typename T = Taken>
class [[nodiscard]] Result {
 public:
  Result(T value) : outcome_(std::move(value)) {}                    // NOLINT(google-explicit-constructor): taken
  Result(Refusal<Reason> refusal) : outcome_(std::move(refusal)) {}  // NOLINT(google-explicit-constructor)

  [[nodiscard]] static Result refused(Reason reason, std::string message) {
    return Refusal<Reason>{reason, std::move(message)};
  }

  [[nodiscard]] bool taken() const noexcept { return std::holds_alternative<T>(outcome_); }
  explicit operator bool() const noexcept { return taken(); }

  // Only when taken().
  [[nodiscard]] const T& value() const { return std::get<T>(outcome_); }
  // Only when refused.
  [[nodiscard]] Reason reason() const { return std::get<Refusal<Reason>>(outcome_).reason; }
  [[nodiscard]] const std::string& message() const { return std::get<Refusal<Reason>>(outcome_).message; }

 private:
  std::variant<T, Refusal<Reason>> outcome_;
};

}  // namespace leadtime
