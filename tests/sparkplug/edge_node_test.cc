#include "catenary/sparkplug/edge_node.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "catenary/sparkplug/topic.h"
#include "node_tool.h"

namespace catenary::sparkplug {
namespace {

using nlohmann::json;

constexpr double kT0 = 1765650000.0;  // epoch s

CatalogueSpec spec(int ropes) {
  CatalogueSpec s;
  s.rope_count = ropes;
  s.harmonic_count = 2;
  s.alarms = {{alarm::collision_id(1), "%"}, {alarm::imbalance_id(ropes), "%"}};
  return s;
}

EdgeNodeOptions options(std::string host = "") {
  return {"yaoqiao", "catenaryd-main", "main", std::move(host), "sparkplug"};
}

Payload decoded(const Publication& p) {
  std::string error;
  auto payload = decode_payload(p.payload, &error);
  EXPECT_TRUE(payload) << error;
  return payload.value_or(Payload{});
}

const Metric* named(const Payload& p, const std::string& name) {
  for (const Metric& m : p.metrics)
    if (m.name == name) return &m;
  return nullptr;
}

size_t index(const EdgeNode& node, const std::string& name) { return *node.catalogue().index(name); }

MetricUpdate update(const EdgeNode& node, const std::string& name, Value v, double t_s) {
  return {index(node, name), std::move(v), to_ms(t_s)};
}

std::string state_json(bool online, std::uint64_t ms) {
  return json{{"online", online}, {"timestamp", ms}}.dump();
}

std::string ncmd_rebirth() {
  Payload p;
  p.timestamp_ms = to_ms(kT0);
  Metric m;
  m.name = "Node Control/Rebirth";
  m.datatype = DataType::kBoolean;
  m.value = true;
  p.metrics.push_back(m);
  return encode_payload(p);
}

// A DCMD as a host writes it: the alias from the DBIRTH and the value, no name.
std::string dcmd(std::uint64_t alias, DataType type, Value v) {
  Payload p;
  p.timestamp_ms = to_ms(kT0);
  Metric m;
  m.alias = alias;
  m.datatype = type;
  m.value = std::move(v);
  p.metrics.push_back(m);
  return encode_payload(p);
}

// tck-id-topics-nbirth-bdseq-increment, ...-will-message-payload-bdSeq: 0 first, +1 per
// CONNECT, 255 -> 0; the will is NDEATH at QoS 1, not retained, without seq.
TEST(EdgeNode, EachConnectGetsTheNextBdSeqInItsNdeathWill) {
  EdgeNode fresh(options(), Catalogue::build(spec(4)), std::nullopt);
  EXPECT_FALSE(fresh.bd_seq());
  ConnectPlan plan = fresh.prepare_connect(kT0);
  EXPECT_EQ(plan.bd_seq, 0);
  EXPECT_EQ(plan.will.topic, "spBv1.0/yaoqiao/NDEATH/catenaryd-main");
  EXPECT_EQ(plan.will.qos, 1);
  EXPECT_FALSE(plan.will.retain);
  const Payload will = decoded(plan.will);
  EXPECT_FALSE(will.seq);
  ASSERT_EQ(will.metrics.size(), 1u);
  EXPECT_EQ(will.metrics[0].name, "bdSeq");
  EXPECT_EQ(will.metrics[0].datatype, DataType::kInt64);
  EXPECT_EQ(will.metrics[0].value, Value(std::int64_t{0}));
  EXPECT_EQ(fresh.prepare_connect(kT0 + 1).bd_seq, 1);

  // Kept across restarts by the caller: the next process goes on from it, and wraps.
  EdgeNode restarted(options(), Catalogue::build(spec(4)), std::uint8_t{254});
  EXPECT_EQ(restarted.prepare_connect(kT0).bd_seq, 255);
  EXPECT_EQ(restarted.prepare_connect(kT0).bd_seq, 0);
  EXPECT_EQ(restarted.bd_seq(), 0);
}

TEST(EdgeNode, StatesTheMqttOptionsItNeeds) {
  const MqttRequirements r = EdgeNode::mqtt_requirements();
  EXPECT_EQ(r.protocol_version, 5);
  EXPECT_TRUE(r.clean_start);
  EXPECT_EQ(r.session_expiry_s, 0u);
  EXPECT_EQ(r.will_qos, 1);
  EXPECT_FALSE(r.will_retain);
  EXPECT_EQ(r.subscribe_qos, 1);
  EXPECT_EQ(r.publish_qos, 0);
  EXPECT_EQ(r.disconnect_reason_code, 0x04);
}

// tck-id-message-flow-edge-node-ncmd-subscribe, -device-dcmd-subscribe: QoS 1, before births.
TEST(EdgeNode, SubscribesToItsCommandsAndThePrimaryHostsState) {
  EdgeNode plain(options(), Catalogue::build(spec(4)), std::nullopt);
  const auto subs = plain.subscriptions();
  ASSERT_EQ(subs.size(), 2u);
  EXPECT_EQ(subs[0].topic, "spBv1.0/yaoqiao/NCMD/catenaryd-main");
  EXPECT_EQ(subs[1].topic, "spBv1.0/yaoqiao/DCMD/catenaryd-main/main");
  for (const auto& s : subs) EXPECT_EQ(s.qos, 1);
  EdgeNode hosted(options("scada"), Catalogue::build(spec(4)), std::nullopt);
  ASSERT_EQ(hosted.subscriptions().size(), 3u);
  EXPECT_EQ(hosted.subscriptions()[2].topic, "spBv1.0/STATE/scada");
}

TEST(EdgeNode, BirthsDeclareEveryMetricWithTypeAliasUnitAndCurrentValue) {
  for (int ropes : {4, 6}) {
    EdgeNode node(options(), Catalogue::build(spec(ropes)), std::uint8_t{9});
    const ConnectPlan plan = node.prepare_connect(kT0);
    node.update({update(node, "rope/1/tension_n", 101000.0, kT0 - 1)}, kT0);  // before the connection
    const EdgeOutput out = node.on_connected(kT0 + 0.5);
    ASSERT_EQ(out.publications.size(), 2u);
    EXPECT_EQ(node.state(), SessionState::kOnline);

    const Publication& nb = out.publications[0];
    EXPECT_EQ(nb.topic, "spBv1.0/yaoqiao/NBIRTH/catenaryd-main");
    EXPECT_EQ(nb.qos, 0);
    EXPECT_FALSE(nb.retain);
    const Payload n = decoded(nb);
    EXPECT_EQ(n.seq, 0u);
    EXPECT_EQ(n.timestamp_ms, to_ms(kT0 + 0.5));
    const Metric* bd = named(n, "bdSeq");
    ASSERT_NE(bd, nullptr);
    EXPECT_EQ(bd->value, Value(std::int64_t{plan.bd_seq}));
    EXPECT_EQ(bd->datatype, DataType::kInt64);
    const Metric* rebirth = named(n, "Node Control/Rebirth");
    ASSERT_NE(rebirth, nullptr);
    EXPECT_EQ(rebirth->datatype, DataType::kBoolean);
    EXPECT_EQ(rebirth->value, Value(false));
    EXPECT_FALSE(rebirth->alias);

    const Publication& db = out.publications[1];
    EXPECT_EQ(db.topic, "spBv1.0/yaoqiao/DBIRTH/catenaryd-main/main");
    const Payload d = decoded(db);
    EXPECT_EQ(d.seq, 1u);
    ASSERT_EQ(d.metrics.size(), node.catalogue().size());
    std::set<std::uint64_t> aliases = {*bd->alias};
    for (size_t i = 0; i < d.metrics.size(); ++i) {
      const Metric& m = d.metrics[i];
      const MetricDefinition& def = node.catalogue().metrics()[i];
      EXPECT_EQ(m.name, def.name);
      EXPECT_EQ(m.alias, def.alias);
      EXPECT_EQ(m.datatype, def.datatype);
      EXPECT_TRUE(m.timestamp_ms);
      EXPECT_TRUE(aliases.insert(*m.alias).second) << "alias " << *m.alias << " twice";
      if (!def.unit.empty()) {
        ASSERT_NE(m.property("engUnit"), nullptr) << def.name;
        EXPECT_EQ(m.property("engUnit")->value, Value(def.unit));
      }
    }
    EXPECT_EQ(named(d, "rope/1/tension_n")->value, Value(101000.0));
    EXPECT_EQ(named(d, "rope/1/tension_n")->timestamp_ms, to_ms(kT0 - 1));
    EXPECT_TRUE(named(d, "rope/2/tension_n")->is_null());  // no value yet
    EXPECT_EQ(named(d, "alarm/collision/catenary-1-2/ack")->value, Value(false));
    EXPECT_TRUE(named(d, "rope/" + std::to_string(ropes) + "/imbalance_max"));
  }
}

// tck-id-payloads-alias-data-cmd-requirement, -ddata-seq-inc, -data-publish-dbirth-change.
TEST(EdgeNode, DataGoesByAliasWithSequenceNumbersWrappingAt256AndOnlyWhatChanged) {
  EdgeNode node(options(), Catalogue::build(spec(4)), std::nullopt);
  node.prepare_connect(kT0);
  node.on_connected(kT0);  // seq 0, 1
  std::uint64_t expected = 2;
  for (int i = 0; i < 300; ++i) {
    const EdgeOutput out = node.update({update(node, "rope/2/tension_n", 100000.0 + i, kT0 + i)}, kT0 + i);
    ASSERT_EQ(out.publications.size(), 1u);
    const Payload p = decoded(out.publications[0]);
    EXPECT_EQ(p.seq, expected % 256);
    ++expected;
    ASSERT_EQ(p.metrics.size(), 1u);
    EXPECT_FALSE(p.metrics[0].name);
    EXPECT_FALSE(p.metrics[0].send_datatype);
    EXPECT_EQ(p.metrics[0].alias, node.catalogue().metrics()[index(node, "rope/2/tension_n")].alias);
    EXPECT_EQ(p.metrics[0].timestamp_ms, to_ms(kT0 + i));
    EXPECT_EQ(out.publications[0].topic, "spBv1.0/yaoqiao/DDATA/catenaryd-main/main");
  }
  // The same value again is no news.
  EXPECT_TRUE(node.update({update(node, "rope/2/tension_n", 100299.0, kT0 + 400)}, kT0 + 400).publications.empty());
  // Several metrics: in time order in one message.
  const EdgeOutput out = node.update({update(node, "rope/1/imbalance", 1.02, kT0 + 502),
                                      update(node, "rope/3/imbalance", 0.98, kT0 + 501),
                                      update(node, "winder/operating_state", std::string("steady"), kT0 + 500)},
                                     kT0 + 503);
  const Payload p = decoded(out.publications[0]);
  ASSERT_EQ(p.metrics.size(), 3u);
  EXPECT_LE(*p.metrics[0].timestamp_ms, *p.metrics[1].timestamp_ms);
  EXPECT_LE(*p.metrics[1].timestamp_ms, *p.metrics[2].timestamp_ms);
  EXPECT_EQ(node.counters().data_messages, 301u);
}

TEST(EdgeNode, ARebirthRequestRepublishesBothBirthsWithTheSameBdSeq) {
  EdgeNode node(options(), Catalogue::build(spec(4)), std::uint8_t{41});
  const std::uint8_t bd = node.prepare_connect(kT0).bd_seq;
  node.on_connected(kT0);
  node.update({update(node, "catenary/3/f1_hz", 3.25, kT0 + 1)}, kT0 + 1);
  const EdgeOutput out = node.on_message("spBv1.0/yaoqiao/NCMD/catenaryd-main", ncmd_rebirth(), kT0 + 2);
  ASSERT_EQ(out.publications.size(), 2u);
  const Payload n = decoded(out.publications[0]);
  EXPECT_EQ(n.seq, 0u);
  EXPECT_EQ(named(n, "bdSeq")->value, Value(std::int64_t{bd}));
  const Payload d = decoded(out.publications[1]);
  EXPECT_EQ(d.seq, 1u);
  EXPECT_EQ(named(d, "catenary/3/f1_hz")->value, Value(3.25));
  EXPECT_EQ(node.counters().rebirths, 1u);
  // The next data continues from the new births.
  EXPECT_EQ(decoded(node.update({update(node, "catenary/3/f1_hz", 3.5, kT0 + 3)}, kT0 + 3).publications[0]).seq, 2u);
}

TEST(EdgeNode, AnIntentionalDisconnectPublishesTheNdeathFirst) {
  EdgeNode node(options(), Catalogue::build(spec(4)), std::nullopt);
  node.prepare_connect(kT0);
  node.prepare_connect(kT0);  // bdSeq 1
  node.on_connected(kT0);
  const EdgeOutput out = node.disconnect(kT0 + 5);
  ASSERT_EQ(out.publications.size(), 1u);
  EXPECT_EQ(out.publications[0].topic, "spBv1.0/yaoqiao/NDEATH/catenaryd-main");
  EXPECT_EQ(named(decoded(out.publications[0]), "bdSeq")->value, Value(std::int64_t{1}));
  EXPECT_EQ(node.state(), SessionState::kDisconnected);
  EXPECT_TRUE(node.update({update(node, "rope/1/tension_n", 1.0, kT0 + 6)}, kT0 + 6).publications.empty());
}

// tck-id-message-flow-edge-node-birth-publish-phid-wait(-online, -timestamp), -phid-offline,
// -termination-host-offline-timestamp; store and forward with is_historical.
TEST(EdgeNode, WithAPrimaryHostItWaitsForItAndForwardsWhatCameWhileItWasAway) {
  MemoryForwardStore store(100);
  EdgeNode node(options("scada"), Catalogue::build(spec(4)), std::nullopt, &store);
  node.prepare_connect(kT0);
  EXPECT_TRUE(node.on_connected(kT0).publications.empty());
  EXPECT_EQ(node.state(), SessionState::kWaitingForHost);
  // Another host's STATE, and a malformed one, change nothing.
  EXPECT_TRUE(node.on_message("spBv1.0/STATE/other", state_json(true, 5000), kT0).publications.empty());
  EXPECT_FALSE(node.on_message("spBv1.0/STATE/scada", R"({"online":"yes"})", kT0).problems.empty());
  EXPECT_EQ(node.state(), SessionState::kWaitingForHost);

  const EdgeOutput online = node.on_message("spBv1.0/STATE/scada", state_json(true, 5000), kT0 + 1);
  ASSERT_EQ(online.publications.size(), 2u);  // NBIRTH, DBIRTH; nothing stored yet
  EXPECT_EQ(node.state(), SessionState::kOnline);

  // A late will of the host's previous session (older timestamp) is ignored.
  const EdgeOutput old = node.on_message("spBv1.0/STATE/scada", state_json(false, 4000), kT0 + 2);
  EXPECT_TRUE(old.publications.empty());
  EXPECT_FALSE(old.disconnect);
  EXPECT_EQ(node.counters().stale_states, 1u);

  // The host goes offline: NDEATH and disconnect.
  const EdgeOutput offline = node.on_message("spBv1.0/STATE/scada", state_json(false, 5000), kT0 + 3);
  EXPECT_TRUE(offline.disconnect);
  ASSERT_EQ(offline.publications.size(), 1u);
  EXPECT_EQ(offline.publications[0].topic, "spBv1.0/yaoqiao/NDEATH/catenaryd-main");
  node.on_connection_lost(kT0 + 3);

  // While it is away the data is kept, changes only.
  node.update({update(node, "rope/1/tension_n", 100.0, kT0 + 4)}, kT0 + 4);
  node.update({update(node, "rope/1/tension_n", 100.0, kT0 + 5), update(node, "alarm/collision/catenary-1-2/active", true, kT0 + 5)}, kT0 + 5);
  node.update({update(node, "rope/1/tension_n", 110.0, kT0 + 6)}, kT0 + 6);
  EXPECT_EQ(store.size(), 3u);
  EXPECT_EQ(node.counters().stored, 3u);

  // Reconnect (a new bdSeq), the retained offline STATE first, then the host returns.
  EXPECT_EQ(node.prepare_connect(kT0 + 7).bd_seq, 1);
  EXPECT_TRUE(node.on_connected(kT0 + 7).publications.empty());
  EXPECT_TRUE(node.on_message("spBv1.0/STATE/scada", state_json(false, 5000), kT0 + 7).publications.empty());
  node.update({update(node, "rope/1/tension_n", 120.0, kT0 + 8)}, kT0 + 8);
  const EdgeOutput back = node.on_message("spBv1.0/STATE/scada", state_json(true, 9000), kT0 + 9);
  ASSERT_EQ(back.publications.size(), 2u + 4u);
  const Payload db = decoded(back.publications[1]);
  EXPECT_EQ(named(db, "rope/1/tension_n")->value, Value(120.0));  // the birth has the latest
  const std::uint64_t tension_alias = node.catalogue().metrics()[index(node, "rope/1/tension_n")].alias;
  std::vector<double> history;
  for (size_t i = 2; i < back.publications.size(); ++i) {
    const Publication& pub = back.publications[i];
    EXPECT_EQ(pub.topic, "spBv1.0/yaoqiao/DDATA/catenaryd-main/main");
    ASSERT_TRUE(pub.stored_id);
    const Payload p = decoded(pub);
    EXPECT_EQ(p.seq, i);  // after NBIRTH 0 and DBIRTH 1
    for (const Metric& m : p.metrics) {
      EXPECT_TRUE(m.is_historical);
      EXPECT_FALSE(m.name);
      ASSERT_TRUE(m.alias);
      if (*m.alias == tension_alias) {
        history.push_back(std::get<double>(*resolve(m.value, DataType::kDouble, nullptr)));
      }
    }
    store.remove(*pub.stored_id);  // as the caller does once the client took it
  }
  EXPECT_EQ(history, (std::vector<double>{100.0, 110.0, 120.0}));
  EXPECT_EQ(store.size(), 0u);
  EXPECT_EQ(node.counters().forwarded, 4u);
  // Live again.
  EXPECT_FALSE(decoded(node.update({update(node, "rope/1/tension_n", 130.0, kT0 + 10)}, kT0 + 10).publications[0])
                   .metrics[0].is_historical);
}

TEST(EdgeNode, AFullStoreLosesTheNewRecordsAndSaysSo) {
  MemoryForwardStore store(1);
  EdgeNode node(options("scada"), Catalogue::build(spec(4)), std::nullopt, &store);
  node.update({update(node, "rope/1/tension_n", 1.0, kT0)}, kT0);
  const EdgeOutput out = node.update({update(node, "rope/1/tension_n", 2.0, kT0 + 1)}, kT0 + 1);
  EXPECT_EQ(store.size(), 1u);
  EXPECT_EQ(node.counters().store_refused, 1u);
  EXPECT_FALSE(out.problems.empty());
}

TEST(EdgeNode, AlarmCommandsComeOutInTheNativeForm) {
  EdgeNode node(options(), Catalogue::build(spec(4)), std::nullopt);
  node.prepare_connect(kT0);
  node.on_connected(kT0);
  auto alias = [&](const std::string& name) { return node.catalogue().metrics()[index(node, name)].alias; };
  const std::string topic = "spBv1.0/yaoqiao/DCMD/catenaryd-main/main";

  EdgeOutput ack = node.on_message(topic, dcmd(alias("alarm/collision/catenary-1-2/ack"), DataType::kBoolean, true), kT0);
  ASSERT_EQ(ack.commands.size(), 1u);
  EXPECT_EQ(ack.commands[0].name, "alarm/ack");
  EXPECT_EQ(json::parse(ack.commands[0].payload), json::parse(R"({"alarm":"collision/catenary-1-2","by":"sparkplug"})"));

  EdgeOutput shelve = node.on_message(topic, dcmd(alias("alarm/imbalance/rope-4/shelve_s"), DataType::kDouble, 3600.0), kT0);
  ASSERT_EQ(shelve.commands.size(), 1u);
  EXPECT_EQ(shelve.commands[0].name, "alarm/shelve");
  EXPECT_EQ(json::parse(shelve.commands[0].payload),
            json::parse(R"({"alarm":"imbalance/rope-4","by":"sparkplug","duration_s":3600.0})"));

  EdgeOutput unshelve = node.on_message(topic, dcmd(alias("alarm/imbalance/rope-4/unshelve"), DataType::kBoolean, true), kT0);
  ASSERT_EQ(unshelve.commands.size(), 1u);
  EXPECT_EQ(unshelve.commands[0].name, "alarm/unshelve");

  // By name too, and without a datatype (the birth's applies).
  Payload by_name;
  Metric m;
  m.name = "alarm/collision/catenary-1-2/ack";
  m.datatype = DataType::kBoolean;
  m.send_datatype = false;
  m.value = true;
  by_name.metrics.push_back(m);
  EXPECT_EQ(node.on_message(topic, encode_payload(by_name), kT0).commands.size(), 1u);

  // Refused: read-only, wrong type, a shelf of 0 s, unknown alias; false asks for nothing.
  EXPECT_TRUE(node.on_message(topic, dcmd(alias("alarm/collision/catenary-1-2/active"), DataType::kBoolean, true), kT0).commands.empty());
  EXPECT_TRUE(node.on_message(topic, dcmd(alias("alarm/collision/catenary-1-2/ack"), DataType::kString, std::string("yes")), kT0).commands.empty());
  EXPECT_TRUE(node.on_message(topic, dcmd(alias("alarm/imbalance/rope-4/shelve_s"), DataType::kDouble, 0.0), kT0).commands.empty());
  EXPECT_TRUE(node.on_message(topic, dcmd(99999, DataType::kBoolean, true), kT0).commands.empty());
  EXPECT_EQ(node.counters().bad_commands, 4u);
  const EdgeOutput no = node.on_message(topic, dcmd(alias("alarm/collision/catenary-1-2/ack"), DataType::kBoolean, false), kT0);
  EXPECT_TRUE(no.commands.empty());
  EXPECT_TRUE(no.problems.empty());
  // Garbage and other devices' commands.
  EXPECT_FALSE(node.on_message(topic, "\xff\xff", kT0).problems.empty());
  EXPECT_FALSE(node.on_message("spBv1.0/yaoqiao/DCMD/catenaryd-main/other", dcmd(1, DataType::kBoolean, true), kT0).problems.empty());
}

TEST(EdgeNode, ANewCatalogueIsAnnouncedByNewBirthsKeepingTheValues) {
  EdgeNode node(options(), Catalogue::build(spec(4)), std::nullopt);
  node.prepare_connect(kT0);
  node.on_connected(kT0);
  node.update({update(node, "rope/1/tension_n", 5.0, kT0)}, kT0);
  const EdgeOutput out = node.replace_catalogue(Catalogue::build(spec(6)), kT0 + 1);
  ASSERT_EQ(out.publications.size(), 2u);
  const Payload d = decoded(out.publications[1]);
  EXPECT_EQ(named(d, "rope/1/tension_n")->value, Value(5.0));
  EXPECT_TRUE(named(d, "rope/6/tension_n"));
}

// The births and data as sparkplug-payload (the Eclipse Tahu JavaScript codec) reads them.
TEST(CrossCheck, BirthsAndDataOfTheEdgeNodeDecodeInSparkplugPayload) {
  REQUIRE_NODE_TOOL();
  EdgeNode node(options(), Catalogue::build(spec(4)), std::nullopt);
  node.prepare_connect(kT0);
  node.update({update(node, "rope/3/tension_n", 123456.5, kT0)}, kT0);
  const EdgeOutput births = node.on_connected(kT0 + 1);
  std::string error;
  const auto nb = testing::node_decode(births.publications[0].payload, &error);
  ASSERT_TRUE(nb) << error;
  EXPECT_EQ((*nb)["seq"], "0");
  bool rebirth = false, bd = false;
  for (const auto& m : (*nb)["metrics"]) {
    if (m["name"] == "Node Control/Rebirth") rebirth = m["value"] == false && m["alias"].is_null() && m["datatype"] == 11;
    if (m["name"] == "bdSeq") bd = m["value"] == "0" && m["datatype"] == 4;
  }
  EXPECT_TRUE(rebirth);
  EXPECT_TRUE(bd);
  const auto db = testing::node_decode(births.publications[1].payload, &error);
  ASSERT_TRUE(db) << error;
  EXPECT_EQ((*db)["seq"], "1");
  ASSERT_EQ((*db)["metrics"].size(), node.catalogue().size());
  const auto& tension = (*db)["metrics"][index(node, "rope/3/tension_n")];
  EXPECT_EQ(tension["name"], "rope/3/tension_n");
  EXPECT_EQ(tension["value"], 123456.5);
  EXPECT_EQ(tension["properties"]["engUnit"]["value"], "N");
  EXPECT_EQ(tension["timestamp"], std::to_string(to_ms(kT0)));
  const auto& event = (*db)["metrics"][index(node, "alarm/imbalance/rope-4/event_id")];
  EXPECT_EQ(event["datatype"], 8);
  EXPECT_EQ(event["isNull"], true);

  const EdgeOutput data = node.update({update(node, "rope/3/tension_n", 123000.0, kT0 + 2)}, kT0 + 2);
  const auto dd = testing::node_decode(data.publications[0].payload, &error);
  ASSERT_TRUE(dd) << error;
  EXPECT_EQ((*dd)["seq"], "2");
  ASSERT_EQ((*dd)["metrics"].size(), 1u);
  EXPECT_TRUE((*dd)["metrics"][0]["name"].is_null());
  EXPECT_EQ((*dd)["metrics"][0]["alias"], tension["alias"]);
  EXPECT_EQ((*dd)["metrics"][0]["wire"]["field"], "doubleValue");
  EXPECT_EQ((*dd)["metrics"][0]["wire"]["value"], 123000.0);
}

}  // namespace
}  // namespace catenary::sparkplug
