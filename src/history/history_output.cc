#include "catenary/history/history_output.h"

#include "catenary/wire/command.h"

namespace catenary::history {

std::unique_ptr<HistoryOutput> HistoryOutput::open(const HistoryOptions& options, std::string* error) {
  auto h = History::open(options, error);
  if (!h) return nullptr;
  return std::unique_ptr<HistoryOutput>(new HistoryOutput(std::move(h)));
}

void HistoryOutput::consume(const std::vector<wire::OutMessage>& messages, double now_s,
                            std::vector<wire::OutMessage>& more) {
  (void)now_s;  // the messages carry their own times
  for (const wire::OutMessage& m : messages)
    for (wire::OutMessage& answer : history_->on_output(m)) more.push_back(std::move(answer));
}

bool HistoryOutput::command(std::string_view name, std::string_view payload, double now_s,
                            std::vector<wire::OutMessage>& more) {
  if (name != wire::kBaselineCommand) return false;
  more.push_back(history_->baseline_command(payload, now_s));
  return true;
}

}  // namespace catenary::history
