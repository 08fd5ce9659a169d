// estimate/health: the client's drops come in `dropped`, apart from the messages the pipeline
// read (`messages`, `rejected`), and are zero when nothing was dropped.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "catenary/wire/estimate_payloads.h"

namespace catenary::wire {
namespace {

TEST(HealthPayload, CarriesTheClientDropsApartFromTheMessagesRead) {
  ingest::IngestCounters c;
  c.messages = 10;
  c.rejected[static_cast<std::size_t>(ingest::Rejection::kPayloadTooLarge)] = 2;
  const nlohmann::json h = nlohmann::json::parse(health_json(c, {}, 1765650000.0, 0, 0, {}, ClientDrops{3, 5}));
  EXPECT_EQ(h["messages"], 10);
  EXPECT_EQ(h["rejected"]["payload-too-large"], 2);
  EXPECT_EQ(h["dropped"]["oversize"], 3);
  EXPECT_EQ(h["dropped"]["inbox_full"], 5);
}

TEST(HealthPayload, NoDropsAreZeros) {
  const nlohmann::json h = nlohmann::json::parse(health_json({}, {}, 1765650000.0, 0, 0, {}));
  EXPECT_EQ(h["dropped"], (nlohmann::json{{"oversize", 0}, {"inbox_full", 0}}));
}

}  // namespace
}  // namespace catenary::wire
