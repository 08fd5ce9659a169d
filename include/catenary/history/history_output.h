// The trip history as an output of the pipeline (service/output.h): every message the
// pipeline publishes goes to History::on_output; the forecast after each trip comes back as
// estimate/forecast (published, and read back by the pipeline for the forecast/rope-<k>
// warnings); cmd/history/baseline is served here. A trip is written in one SQLite transaction
// at its end (about one a minute; synchronous=FULL costs one fsync of the WAL), so the write
// stays on the caller's path: nothing else of the history does I/O.
#pragma once

#include <memory>
#include <string>

#include "catenary/history/history.h"
#include "catenary/service/output.h"

namespace catenary::history {

class HistoryOutput final : public service::Output {
 public:
  // nullptr and `error` (naming the file) when the history cannot be opened.
  static std::unique_ptr<HistoryOutput> open(const HistoryOptions& options, std::string* error);

  std::string_view name() const override { return "history"; }
  void consume(const std::vector<wire::OutMessage>& messages, double now_s,
               std::vector<wire::OutMessage>& more) override;
  bool command(std::string_view name, std::string_view payload, double now_s,
               std::vector<wire::OutMessage>& more) override;

  History& history() { return *history_; }

 private:
  explicit HistoryOutput(std::unique_ptr<History> history) : history_(std::move(history)) {}
  std::unique_ptr<History> history_;
};

}  // namespace catenary::history
