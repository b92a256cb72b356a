#pragma once

// A request target's query ("stream=odometry&limit=50", "subject=R%201"),
// parsed once by the router: names and values %-decoded, '+' a space.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace leadtime::server {

class Query {
 public:
  struct Parameter {
    std::string name;
    std::string value;
    bool malformed = false;  // a %-escape that is not '%' and two hex digits
  };

  Query() = default;
  // `text`: the query, without its '?'.
  explicit Query(std::string_view text);
  // The query of a request target ("/ws/sessions/3?token=T"); none without a '?'.
  [[nodiscard]] static Query of_target(std::string_view target);

  // The value of the first parameter called `name` ("" for a bare "name");
  // nothing when there is none. Throws Refusal (400) naming the parameter
  // when it holds a malformed %-escape.
  [[nodiscard]] std::optional<std::string> value(std::string_view name) const;
  // Every parameter in order (empty pairs, "a=1&&b=2", left out).
  [[nodiscard]] const std::vector<Parameter>& parameters() const noexcept { return parameters_; }
  // `p`'s value; throws Refusal (400) naming it when it holds a malformed %-escape.
  [[nodiscard]] static const std::string& value_of(const Parameter& p);

 private:
  std::vector<Parameter> parameters_;
};

}  // namespace leadtime::server
