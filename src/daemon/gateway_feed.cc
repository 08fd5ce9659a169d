// The gateway input (docs/sparkplug.md, "Gateways in") wired between the MQTT client and the
// pipeline: Sparkplug messages in, sample blocks and stale notices to the Monitor, rebirth
// requests (NCMD) out on the same connection.
#include <spdlog/spdlog.h>

#include "catenary/daemon/daemon.h"
#include "catenary/sparkplug/topic.h"

namespace catenary::daemon {

namespace {
constexpr double kProblemLogPeriodS = 60;  // the gateway's problems: one line a minute at most
}

// The gateway input is given scale 1, offset 0: the Ingestor applies the channel entry's
// scale and offset, as to the channel's topic (the same entry gave both).
std::unique_ptr<sparkplug::GatewayInput> make_gateway_input(const config::DaemonConfig& config) {
  if (config.sparkplug.channels.empty()) return nullptr;
  sparkplug::GatewayInputOptions g{config.sparkplug.channels, config.sparkplug.reorder_timeout_s,
                                   config.sparkplug.rebirth_min_interval_s};
  for (auto& c : g.channels) c.scale = 1, c.offset = 0;
  return std::make_unique<sparkplug::GatewayInput>(std::move(g));
}

std::vector<std::string> input_subscriptions(const service::Monitor& monitor, const sparkplug::GatewayInput* gateway) {
  std::vector<std::string> out = monitor.subscriptions();
  if (gateway)
    for (const auto& s : gateway->subscriptions()) out.push_back(s.topic);
  return out;
}

bool Daemon::gateway_message(std::string_view topic, std::string_view payload, double now_s) {
  if (!gateway_ || topic.rfind(sparkplug::kNamespace, 0) != 0) return false;
  apply_gateway(gateway_->on_message(topic, payload, now_s), now_s);
  return true;
}

void Daemon::apply_gateway(sparkplug::GatewayOutput result, double now_s) {
  for (const sparkplug::ChannelBlock& b : result.blocks)
    if (!monitor_->on_block(b.channel, b.block, now_s)) ++gateway_problems_;
  for (sparkplug::StaleNotice& n : result.stale) {
    logger_->warn("{}: {}", ingest::channel_name(n.channel), n.reason);
    monitor_->on_source_gone(n.channel, n.t_s, std::move(n.reason));
  }
  for (const sparkplug::Publication& p : result.publications) {
    const mqtt::PublishResult r = client_->publish(p.topic, p.payload, p.qos, p.retain);
    if (r.accepted()) {
      logger_->info("asked for a rebirth on {}", p.topic);
    } else {
      logger_->warn("rebirth request on {} not accepted by the client: {}", p.topic, r.error);
    }
  }
  gateway_problems_ += result.problems.size();
  if (gateway_problems_ > 0 && now_s - gateway_logged_s_ >= kProblemLogPeriodS) {
    logger_->warn("Sparkplug gateways: {} problems since the last report{}{}", gateway_problems_,
                  result.problems.empty() ? "" : ", the latest: ",
                  result.problems.empty() ? "" : result.problems.back());
    gateway_problems_ = 0;
    gateway_logged_s_ = now_s;
  }
}

}  // namespace catenary::daemon
