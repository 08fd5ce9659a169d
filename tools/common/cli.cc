#include "cli.h"

#include <iostream>

#include "catenary/mqtt/topic.h"

namespace catenary::tools {

std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv, const std::string& tool_name) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << tool_name << ": " << e.what() << "\nRun with --help for more information.\n";
    return 2;
  }
  return std::nullopt;
}

bool check_topic_filters(const std::vector<std::string>& filters, const std::string& tool_name) {
  for (const auto& f : filters) {
    if (!mqtt::is_valid_topic_filter(f)) {
      std::cerr << tool_name << ": --topic: not a valid topic filter: \"" << f << "\"\n";
      return false;
    }
  }
  return true;
}

}  // namespace catenary::tools
