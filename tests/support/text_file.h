// Test support: whole text files in and out (the logs of child processes, configurations).
#pragma once

#include <string>
#include <vector>

namespace catenary::test {

// The content of `file`, byte for byte; "" when it cannot be read.
std::string read_text(const std::string& file);

// Replaces the content of `file` with `text`; false when it could not be written.
bool write_text(const std::string& file, const std::string& text);

// The non-empty lines of `file`, without their '\n'.
std::vector<std::string> read_lines(const std::string& file);

}  // namespace catenary::test
