#pragma once

// Reading the project's hand-written text files (world maps, throw
// patterns, recorded ball measurements).

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace leadtime {

// The whole file; throws leadtime::Error "FILE: cannot open the WHAT" (or
// "cannot read").
[[nodiscard]] std::string read_text_file(const std::filesystem::path& file, std::string_view what);

// The words of one line: a '#' starts a comment to the end of the line;
// words are separated by spaces, tabs or a Windows line end's '\r'.

[[nodiscard]] std::vector<std::string_view> split_words(std::string_view line);

}  // namespace leadtime
