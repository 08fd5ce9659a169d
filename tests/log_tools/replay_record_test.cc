// catenary-replay and catenary-record, spawned, against a real broker on a loopback port.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "catenary/wire/recorded_log.h"
#include "catenary/synth/generator.h"
#include "catenary/synth/scenario_reader.h"
#include "mosquitto_broker.h"

namespace catenary {
namespace {

using namespace std::chrono_literals;
using Pair = std::pair<std::string, std::string>;

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A small log of the model: 600 messages of every channel of the paper's hoist.
std::vector<wire::LogRecord> small_log() {
  const nlohmann::json doc = {
      {"hoist_file", std::string(CATENARY_SOURCE_DIR) + "/config/hoists/yaoqiao.json"},
      {"timing", {{"rest_before_first_s", 1}, {"rest_after_last_s", 1}}},
      {"trips", {{{"distance_m", 20}, {"cruise_speed_m_per_s", 2}}}},
  };
  json::Problems p;
  auto s = synth::read_scenario(doc, "", p);
  EXPECT_TRUE(s) << p.text();
  const auto r = synth::generate(*s);
  std::vector<wire::LogRecord> out;
  for (size_t i = 0; i < r.records.size() && i < 600; ++i)
    out.push_back({r.records[i].receive_time_s, r.records[i].topic, r.records[i].payload, std::nullopt});
  return out;
}

void write_log(const std::string& file, const std::vector<wire::LogRecord>& records) {
  std::ofstream out(file, std::ios::binary);
  for (const auto& r : records) ASSERT_TRUE(wire::write_log_record(out, r));
}

std::vector<wire::LogRecord> read_log(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  wire::LogReader reader(in);
  std::vector<wire::LogRecord> out;
  for (auto l = reader.next(); l.kind != wire::LogLine::Kind::kEnd; l = reader.next()) {
    EXPECT_EQ(l.kind, wire::LogLine::Kind::kRecord) << l.error;
    if (l.kind == wire::LogLine::Kind::kRecord) out.push_back(l.record);
  }
  return out;
}

std::vector<Pair> multiset(const std::vector<wire::LogRecord>& records) {
  std::vector<Pair> out;
  for (const auto& r : records) out.emplace_back(r.topic, r.payload);
  std::sort(out.begin(), out.end());
  return out;
}

int run(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class LogTools : public ::testing::Test {
 protected:
  void SetUp() override {
    SKIP_WITHOUT_BROKER();
    std::string error;
    ASSERT_TRUE(broker_.start(&error)) << error;
  }
  std::string broker_args() const { return " --host 127.0.0.1 --port " + std::to_string(broker_.port()); }
  std::string replay(const std::string& log, const std::string& args, const std::string& err) {
    return std::string(CATENARY_REPLAY_PATH) + " " + log + " " + args + broker_args() + " 2>" + err;
  }
  test::MosquittoBroker broker_;
  test::TempDir dir_{"catenary-log-tools"};
};

TEST_F(LogTools, WhatIsReplayedAsFastAsPossibleIsRecordedWithNothingLost) {
  const auto records = small_log();
  const std::string log = dir_.file("in.log"), rec = dir_.file("rec.log"), rec_err = dir_.file("rec.err");
  write_log(log, records);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string port = std::to_string(broker_.port()), count = std::to_string(records.size());
    if (!std::freopen(rec_err.c_str(), "w", stderr)) ::_exit(127);
    ::execl(CATENARY_RECORD_PATH, CATENARY_RECORD_PATH, "--out", rec.c_str(), "--prefix", "catenary/yaoqiao/main",
            "--count", count.c_str(), "--duration", "30", "--host", "127.0.0.1", "--port", port.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ASSERT_TRUE(test::eventually([&] { return slurp(rec_err).find("connected") != std::string::npos; }, 10s))
      << slurp(rec_err);
  std::this_thread::sleep_for(300ms);  // the SUBACK
  const std::string err = dir_.file("replay.err");
  EXPECT_EQ(run(replay(log, "--as-fast-as-possible", err)), 0) << slurp(err);
  EXPECT_NE(slurp(err).find("published " + std::to_string(records.size())), std::string::npos) << slurp(err);
  int status = 0;
  bool exited = test::eventually([&] { return ::waitpid(pid, &status, WNOHANG) == pid; }, 15s);
  if (!exited) {
    ::kill(pid, SIGTERM);
    ::waitpid(pid, &status, 0);
  }
  EXPECT_TRUE(exited) << slurp(rec_err);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << slurp(rec_err);
  const auto recorded = read_log(rec);
  EXPECT_EQ(multiset(recorded), multiset(records));
}

TEST_F(LogTools, RecordStopsOnSigtermAndFlushes) {
  const std::string rec = dir_.file("rec.log"), rec_err = dir_.file("rec.err");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string port = std::to_string(broker_.port());
    if (!std::freopen(rec_err.c_str(), "w", stderr)) ::_exit(127);
    ::execl(CATENARY_RECORD_PATH, CATENARY_RECORD_PATH, "--out", rec.c_str(), "--topic", "x/#", "--host",
            "127.0.0.1", "--port", port.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ASSERT_TRUE(test::eventually([&] { return slurp(rec_err).find("connected") != std::string::npos; }, 10s));
  std::this_thread::sleep_for(300ms);
  test::TestObserver pub(broker_.port(), "pub");
  ASSERT_TRUE(pub.connected(5s));
  EXPECT_EQ(pub.publish("x/a", "{\"t\": 1765650000.0, \"v\": 1}"), 0);
  EXPECT_EQ(pub.publish("y/b", "ignored"), 16);  // no subscriber matches (MQTT 5 reason 16)
  ASSERT_TRUE(test::eventually([&] { return slurp(rec).find("x/a") != std::string::npos; }, 5s));
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const auto recorded = read_log(rec);
  ASSERT_EQ(recorded.size(), 1u);
  EXPECT_EQ(recorded[0].payload, "{\"t\": 1765650000.0, \"v\": 1}");
  const double now = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  EXPECT_NEAR(recorded[0].receive_time_s, now, 30);
}

TEST_F(LogTools, TopicFilterPublishesOnlyMatchingLinesAndBadLinesAreSkippedByNumber) {
  const auto records = small_log();
  const std::string log = dir_.file("in.log");
  write_log(log, records);
  { std::ofstream(log, std::ios::app) << "not a record\n"; }
  test::TestObserver obs(broker_.port(), "observer");
  ASSERT_TRUE(obs.connected(5s));
  ASSERT_TRUE(obs.subscribe("#"));
  const std::string filter = "catenary/yaoqiao/main/in/sheave/+/deflection";
  size_t expected = 0;
  for (const auto& r : records) expected += r.topic.find("/in/sheave/") != std::string::npos;
  ASSERT_GT(expected, 10u);
  const std::string err = dir_.file("replay.err");
  EXPECT_EQ(run(replay(log, "--as-fast-as-possible --topic " + filter, err)), 0) << slurp(err);
  EXPECT_NE(slurp(err).find("line " + std::to_string(records.size() + 1)), std::string::npos) << slurp(err);
  EXPECT_NE(slurp(err).find("skipped 1 bad lines"), std::string::npos) << slurp(err);
  ASSERT_TRUE(test::eventually([&] { return obs.received().size() >= expected; }, 10s));
  std::this_thread::sleep_for(200ms);
  const auto got = obs.received();
  EXPECT_EQ(got.size(), expected);
  for (const auto& m : got) EXPECT_NE(m.topic.find("/in/sheave/"), std::string::npos) << m.topic;
}

TEST_F(LogTools, ShiftToNowMovesEveryTimeByTheSameOffset) {
  auto records = small_log();
  records.resize(100);
  const std::string log = dir_.file("in.log");
  write_log(log, records);
  test::TestObserver obs(broker_.port(), "observer");
  ASSERT_TRUE(obs.connected(5s));
  ASSERT_TRUE(obs.subscribe("#"));
  const double now = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  const double expected_offset = now - records.front().receive_time_s;
  const std::string err = dir_.file("replay.err");
  EXPECT_EQ(run(replay(log, "--speed 1000 --shift-to-now", err)), 0) << slurp(err);
  ASSERT_TRUE(test::eventually([&] { return obs.received().size() >= records.size(); }, 10s));
  std::map<std::string, std::vector<double>> original, shifted;
  auto t_of = [](const std::string& payload) {
    const auto j = nlohmann::json::parse(payload);
    return j.contains("t0") ? j["t0"].get<double>() : j["t"].get<double>();
  };
  for (const auto& r : records) original[r.topic].push_back(t_of(r.payload));
  for (const auto& m : obs.received()) shifted[m.topic].push_back(t_of(m.payload));
  double offset = NAN;
  for (const auto& [topic, ts] : original) {
    ASSERT_EQ(shifted[topic].size(), ts.size()) << topic;
    for (size_t i = 0; i < ts.size(); ++i) {
      const double d = shifted[topic][i] - ts[i];
      if (std::isnan(offset)) offset = d;
      EXPECT_NEAR(d, offset, 1e-5) << topic;  // one offset for all (double rounding only)
    }
  }
  EXPECT_NEAR(offset, expected_offset, 5.0);
}

}  // namespace
}  // namespace catenary
