// catenary-report: the trip history as one self-contained HTML file (docs/history.md,
// "Report"). A thin main over catenary::history. Exit codes: 0 ok, 2 bad arguments or a file
// that cannot be used (message on stderr naming it).
//   catenary-report --history FILE [--from T] [--to T] --out report.html
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <unistd.h>

#include "catenary/history/report.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitUsage = 2;

// Epoch seconds, or an ISO 8601 UTC time YYYY-MM-DDTHH:MM:SSZ (or YYYY-MM-DD).
std::optional<double> parse_time(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (!text.empty() && end && *end == '\0' && std::isfinite(v)) return v;
  std::tm tm{};
  const char* rest = strptime(text.c_str(), "%Y-%m-%dT%H:%M:%S", &tm);
  if (rest && (*rest == '\0' || (rest[0] == 'Z' && rest[1] == '\0'))) return static_cast<double>(timegm(&tm));
  tm = {};
  rest = strptime(text.c_str(), "%Y-%m-%d", &tm);
  if (rest && *rest == '\0') return static_cast<double>(timegm(&tm));
  return std::nullopt;
}

int usage(const std::string& message) {
  std::cerr << "catenary-report: " << message << "\nRun with --help for more information.\n";
  return kExitUsage;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"catenary-report: the trip history as one HTML file (plots, forecast, baseline, alarm statistics)"};
  app.set_version_flag("--version", std::string("catenary-report ") + CATENARY_VERSION);
  std::string history_file, out_file, from_text, to_text;
  app.add_option("--history", history_file, "the history database (docs/history.md)");
  app.add_option("--out", out_file, "the HTML file to write");
  app.add_option("--from", from_text, "first trip end to include: epoch s or YYYY-MM-DDTHH:MM:SSZ");
  app.add_option("--to", to_text, "last trip end to include: epoch s or YYYY-MM-DDTHH:MM:SSZ");
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return usage(e.what());
  }
  if (history_file.empty()) return usage("--history is required");
  if (out_file.empty()) return usage("--out is required");
  std::optional<double> from, to;
  if (!from_text.empty() && !(from = parse_time(from_text)))
    return usage("--from: expected epoch seconds or YYYY-MM-DDTHH:MM:SSZ, found \"" + from_text + "\"");
  if (!to_text.empty() && !(to = parse_time(to_text)))
    return usage("--to: expected epoch seconds or YYYY-MM-DDTHH:MM:SSZ, found \"" + to_text + "\"");
  if (from && to && *to < *from) return usage("--to is before --from");

  std::string error;
  auto store = catenary::history::Store::open(history_file, catenary::history::OpenMode::kReadOnly, &error);
  if (!store) {
    std::cerr << "catenary-report: " << error << '\n';
    return kExitUsage;
  }
  const std::string html = catenary::history::render_report_html(catenary::history::load_report(*store, from, to));

  // Written next to the output and renamed: no half report.
  const std::string tmp = out_file + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      std::cerr << "catenary-report: " << out_file << ": cannot be written (" << tmp << " cannot be created)\n";
      return kExitUsage;
    }
    out << html;
    out.flush();
    if (!out) {
      std::cerr << "catenary-report: " << out_file << ": write failed\n";
      std::remove(tmp.c_str());
      return kExitUsage;
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, out_file, ec);
  if (ec) {
    std::cerr << "catenary-report: " << out_file << ": " << ec.message() << '\n';
    std::remove(tmp.c_str());
    return kExitUsage;
  }
  std::cerr << "catenary-report: " << out_file << ": " << html.size() << " bytes\n";
  return kExitOk;
}
