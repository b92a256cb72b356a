#pragma once

// The words of one line of the project's hand-written text files (world
// maps, throw patterns): a '#' starts a comment to the end of the line;
// words are separated by spaces, tabs or a Windows line end's '\r'.

#include <string_view>
#include <vector>

namespace leadtime {

[[nodiscard]] std::vector<std::string_view> split_words(std::string_view line);

}  // namespace leadtime
