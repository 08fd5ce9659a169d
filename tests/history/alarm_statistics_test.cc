// The EEMUA 191 figures on a made-up transition list with known answers.
#include "catenary/history/alarm_statistics.h"

#include <gtest/gtest.h>

namespace catenary::history {
namespace {

AlarmEventRecord event(std::uint64_t id, double t, const std::string& alarm, const std::string& from, const std::string& to,
                       const std::string& cause = "condition") {
  AlarmEventRecord e;
  e.event_id = id;
  e.t_s = t;
  e.type = alarm.substr(0, alarm.find('/'));
  e.subject = alarm.substr(alarm.find('/') + 1);
  e.from = from;
  e.to = to;
  e.cause = cause;
  e.severity = to == "normal" ? "none" : "warning";
  return e;
}

TEST(AlarmStatistics, RatesStandingChatteringAndTheMostFrequent) {
  const double t0 = 1765650000;
  std::vector<AlarmEventRecord> ev;
  std::uint64_t id = 1;
  // Before the period: raised, still active at its end (standing for the whole hour and more).
  ev.push_back(event(id++, t0 - 100, "imbalance/rope-3", "normal", "unack_active"));
  // Chattering: sensor/x raised 4 times 15 s apart (3 within 60 s), cleared in between.
  for (int i = 0; i < 4; ++i) {
    ev.push_back(event(id++, t0 + 100 + 15 * i, "sensor/x", "normal", "unack_active"));
    ev.push_back(event(id++, t0 + 105 + 15 * i, "sensor/x", "unack_active", "rtn_unack"));
  }
  // An acknowledgement is no annunciation; a re-annunciation (ack_active -> unack_active) is.
  ev.push_back(event(id++, t0 + 700, "collision/catenary-1-2", "normal", "unack_active"));
  ev.push_back(event(id++, t0 + 710, "collision/catenary-1-2", "unack_active", "ack_active", "ack"));
  ev.push_back(event(id++, t0 + 720, "collision/catenary-1-2", "ack_active", "unack_active"));
  ev.push_back(event(id++, t0 + 730, "collision/catenary-1-2", "unack_active", "unack_active"));  // severity only
  // Raised twice more, far apart: frequent but not chattering.
  ev.push_back(event(id++, t0 + 1300, "resonance/catenary-3", "normal", "unack_active"));
  ev.push_back(event(id++, t0 + 1400, "resonance/catenary-3", "unack_active", "rtn_unack"));
  ev.push_back(event(id++, t0 + 2500, "resonance/catenary-3", "rtn_unack", "unack_active"));
  ev.push_back(event(id++, t0 + 2600, "resonance/catenary-3", "unack_active", "rtn_unack"));
  // After the period: not counted.
  ev.push_back(event(id++, t0 + 4000, "resonance/catenary-3", "rtn_unack", "unack_active"));

  const AlarmStatistics s = alarm_statistics(ev, t0, t0 + 3600);
  // Raised in the hour: 4 (sensor) + 2 (collision) + 2 (resonance).
  EXPECT_EQ(s.raised, 8u);
  EXPECT_EQ(s.intervals, 6u);
  EXPECT_DOUBLE_EQ(s.per_10_min, 8.0 / 6.0);
  EXPECT_EQ(s.peak_per_10_min, 4u);  // the first interval: sensor/x four times
  EXPECT_DOUBLE_EQ(s.flood_pct, 0);
  ASSERT_EQ(s.chattering.size(), 1u);
  EXPECT_EQ(s.chattering[0].alarm, "sensor/x");
  ASSERT_EQ(s.standing.size(), 2u);
  EXPECT_EQ(s.standing[0].alarm, "imbalance/rope-3");
  EXPECT_DOUBLE_EQ(s.standing[0].active_s, 3700);
  EXPECT_EQ(s.standing[1].alarm, "collision/catenary-1-2");
  EXPECT_DOUBLE_EQ(s.standing[1].since_t_s, t0 + 700);  // active since it first became active
  ASSERT_EQ(s.most_frequent.size(), 3u);
  EXPECT_EQ(s.most_frequent[0].alarm, "sensor/x");
  EXPECT_EQ(s.most_frequent[0].raised, 4u);
  EXPECT_DOUBLE_EQ(s.most_frequent[0].share_pct, 50);
}

TEST(AlarmStatistics, MoreThanTenInTenMinutesIsAFlood) {
  std::vector<AlarmEventRecord> ev;
  for (int i = 0; i < 11; ++i) ev.push_back(event(static_cast<std::uint64_t>(i + 1), 1000 + 30.0 * i, "sensor/s" + std::to_string(i), "normal", "unack_active"));
  const AlarmStatistics s = alarm_statistics(ev, 1000, 2200);  // two intervals
  EXPECT_EQ(s.peak_per_10_min, 11u);
  EXPECT_DOUBLE_EQ(s.flood_pct, 50);
}

}  // namespace
}  // namespace catenary::history
