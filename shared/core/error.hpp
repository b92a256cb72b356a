#pragma once

#include <stdexcept>
#include <string>

namespace leadtime {

// The one exception type of set-up and configuration code. Its message names
// the file, field or value at fault so a user can act on it.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace leadtime
