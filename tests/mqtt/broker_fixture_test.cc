// The test broker itself: it must listen where it says, restart on the same port, and leave
// nothing behind.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>

#include "mqtt_test_util.h"

namespace catenary::test {
namespace {

TEST(MosquittoBrokerFixture, StartsRestartsOnTheSamePortAndCleansUp) {
  SKIP_WITHOUT_BROKER();
  std::string dir;
  {
    MosquittoBroker broker;
    dir = broker.dir();
    std::string error;
    ASSERT_TRUE(broker.start(&error)) << error;
    const int port = broker.port();
    EXPECT_TRUE(wait_for_port(port, 1s));
    broker.kill();
    EXPECT_FALSE(broker.running());
    EXPECT_FALSE(wait_for_port(port, 100ms));
    ASSERT_TRUE(broker.start(&error)) << error;
    EXPECT_EQ(broker.port(), port);
    ASSERT_TRUE(broker.restart(&error)) << error;
    EXPECT_EQ(broker.port(), port);
    TestObserver o(port, "fixture-observer");
    EXPECT_TRUE(o.connected(kConnectWait)) << broker.log();
    EXPECT_TRUE(std::filesystem::exists(dir + "/mosquitto.conf"));
  }  // the destructor stops the broker and removes its directory
  EXPECT_FALSE(std::filesystem::exists(dir));
}

TEST(MosquittoBrokerFixture, PasswordAndAclFilesAreHonoured) {
  SKIP_WITHOUT_BROKER();
  CATENARY_REQUIRE_PROGRAM("mosquitto_passwd");
  BrokerOptions opts;
  opts.allow_anonymous = false;
  opts.users = {{"alice", "pw-a"}};
  opts.acl = "user alice\ntopic readwrite mine/#\n";
  MosquittoBroker broker(opts);
  std::string error;
  ASSERT_TRUE(broker.start(&error)) << error;
  TestObserver anonymous(broker.port(), "fixture-anon");
  EXPECT_FALSE(anonymous.connected(1s));
  ObserverAuth auth;
  auth.username = "alice";
  auth.password = "pw-a";
  TestObserver alice(broker.port(), "fixture-alice", auth);
  ASSERT_TRUE(alice.connected(kConnectWait)) << broker.log();
  EXPECT_EQ(alice.publish("mine/x", "1"), 16);  // accepted, no subscribers
  EXPECT_EQ(alice.publish("theirs/x", "1"), 0x87);  // not authorized
}

}  // namespace
}  // namespace catenary::test
