// What the broker tools (catenary-record, catenary-replay, catenary-watch) do alike with
// their command line: the parse with its usage error, and the check of --topic filters.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

namespace catenary::tools {

// Parses the command line into `app`: nullopt when the tool goes on; otherwise its exit code:
// 0 after --help (the help printed), 2 (usage) after a bad command line, with
// "<tool_name>: <error>" and a hint to --help on stderr.
std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv, const std::string& tool_name);

// True when every filter is a valid MQTT subscription filter; otherwise false, with
// "<tool_name>: --topic: not a valid topic filter: "<filter>"" on stderr for the first bad one.
bool check_topic_filters(const std::vector<std::string>& filters, const std::string& tool_name);

}  // namespace catenary::tools
