// Name resolution off the network thread (src/mqtt/resolver.h).
#include "resolver.h"

#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <thread>

namespace catenary::mqtt::detail {
namespace {

using namespace std::chrono_literals;

TEST(MqttResolver, NumericAddressesNeedNoLookup) {
  EXPECT_EQ(numeric_address("127.0.0.1").value_or("?"), "127.0.0.1");
  EXPECT_EQ(numeric_address("::1").value_or("?"), "::1");
  EXPECT_FALSE(numeric_address("localhost"));
  EXPECT_FALSE(numeric_address("broker.invalid"));
}

TEST(MqttResolver, LocalhostResolvesThroughTheSystem) {
  const Resolution r = resolve_with_getaddrinfo("localhost", 1883);
  ASSERT_FALSE(r.addresses.empty()) << r.error;
  for (const auto& a : r.addresses) EXPECT_TRUE(numeric_address(a)) << a;
}

// A name server that does not answer for 2 s: wait() returns after its timeout each time,
// a second start() does not start a second lookup, and the answer comes once it is there.
TEST(MqttResolver, AHangingLookupNeitherBlocksTheCallerNorMultiplies) {
  auto calls = std::make_shared<std::atomic<int>>(0);
  Resolver r([calls](const std::string&, int) {
    ++*calls;
    std::this_thread::sleep_for(2s);
    return Resolution{{"192.0.2.7"}, {}};
  });
  r.start("broker.site", 1883);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(r.wait(100ms));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
  r.start("broker.site", 1883);
  EXPECT_FALSE(r.wait(100ms));
  const auto answer = r.wait(5s);
  ASSERT_TRUE(answer);
  EXPECT_EQ(answer->addresses, std::vector<std::string>{"192.0.2.7"});
  EXPECT_EQ(calls->load(), 1);
  EXPECT_FALSE(r.wait(10ms)) << "an answer is returned once";
}

TEST(MqttResolver, AnErrorComesBackAsText) {
  Resolver r([](const std::string&, int) { return Resolution{{}, "Name or service not known"}; });
  r.start("broker.invalid", 1883);
  const auto answer = r.wait(5s);
  ASSERT_TRUE(answer);
  EXPECT_TRUE(answer->addresses.empty());
  EXPECT_EQ(answer->error, "Name or service not known");
}

}  // namespace
}  // namespace catenary::mqtt::detail
