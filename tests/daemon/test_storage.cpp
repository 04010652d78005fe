// The session index (SQLite) and the durable session directory.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/durable_file.hpp"
#include "common/located_error.hpp"
#include "common/read_file.hpp"
#include "rig.hpp"
#include "session/plan_admission.hpp"
#include "storage/config_hash.hpp"
#include "storage/event_log.hpp"
#include "storage/session_store.hpp"

namespace calstand::daemon {
namespace {

TEST(SessionStore, UpsertListGetRoundTrip) {
  const std::string dir = testing::Rig::make_temp_dir();
  {
    auto store = SessionStore::open(dir + "/standd.db");
    ASSERT_TRUE(store.ok()) << store.error().message;
    SessionRow r;
    r.id = "a";
    r.state = SessionState::acquiring;
    r.step = 3;
    r.steps = 12;
    r.plan_name = "demo";
    r.dut = "SN 'quoted'";
    r.created_utc = "2026-12-12T10:00:00Z";
    ASSERT_TRUE(store->upsert(r).ok());
    r.state = SessionState::done;
    r.step = 12;
    ASSERT_TRUE(store->upsert(r).ok());
  }
  auto store = SessionStore::open(dir + "/standd.db");  // reopened: data is on disk
  ASSERT_TRUE(store.ok());
  auto rows = store->list();
  ASSERT_TRUE(rows.ok());
  ASSERT_EQ(rows->size(), 1u);
  EXPECT_EQ((*rows)[0].state, SessionState::done);
  EXPECT_EQ((*rows)[0].step, 12);
  EXPECT_EQ((*rows)[0].dut, "SN 'quoted'");
  EXPECT_FALSE(store->get("b").value().has_value());
}

TEST(SessionStore, UnwritablePathIsAnError) {
  auto store = SessionStore::open("/nonexistent-dir/standd.db");
  EXPECT_FALSE(store.ok());
}

// events.jsonl, the record Last-Event-ID replays from: what was appended comes back in order,
// `after_id` filters, a torn last line (a crash mid-write) is dropped and cut off, and the
// next append after the cut reads back whole.
TEST(EventLog, AppendReadAfterIdAndATornTail) {
  const std::string dir = testing::Rig::make_temp_dir();
  const std::string path = dir + "/" + kEventLogName;
  auto empty = read_event_log(path);
  ASSERT_TRUE(empty.ok()) << empty.error().message;  // no file yet: an empty log
  EXPECT_EQ(empty->last_id, 0u);
  EXPECT_FALSE(empty->torn);
  const std::vector<LoggedEvent> sent{{1, "state", {{"state", "queued"}}},
                                      {2, "step", {{"step", 1}, {"note", "a\nb"}}},
                                      {3, "end", {{"state", "done"}}}};
  for (const auto& e : sent) ASSERT_TRUE(append_event(path, e).ok());
  auto all = read_event_log(path);
  ASSERT_TRUE(all.ok());
  ASSERT_EQ(all->events.size(), 3u);
  for (std::size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(all->events[i].id, sent[i].id);
    EXPECT_EQ(all->events[i].event, sent[i].event);
    EXPECT_EQ(all->events[i].data, sent[i].data);
  }
  auto after = read_event_log(path, 1);
  ASSERT_TRUE(after.ok());
  ASSERT_EQ(after->events.size(), 2u);
  EXPECT_EQ(after->events[0].id, 2u);
  EXPECT_EQ(after->last_id, 3u);

  const auto whole_bytes = std::filesystem::file_size(path);
  std::ofstream(path, std::ios::app) << R"({"id":4,"event":"st)";  // torn mid-line
  auto torn = read_event_log(path);
  ASSERT_TRUE(torn.ok());
  EXPECT_TRUE(torn->torn);
  EXPECT_EQ(torn->last_id, 3u);
  EXPECT_EQ(torn->good_bytes, whole_bytes);
  ASSERT_TRUE(truncate_torn_tail(path, *torn).ok());
  EXPECT_EQ(std::filesystem::file_size(path), whole_bytes);
  ASSERT_TRUE(append_event(path, {4, "state", {{"state", "moving"}}}).ok());
  auto again = read_event_log(path, 3);
  ASSERT_TRUE(again.ok());
  EXPECT_FALSE(again->torn);
  ASSERT_EQ(again->events.size(), 1u);
  EXPECT_EQ(again->events[0].data["state"], "moving");
  std::filesystem::remove_all(dir);
}

TEST(DurableFile, WritesAndReplaces) {
  const std::string dir = testing::Rig::make_temp_dir();
  ASSERT_TRUE(write_file_durably(dir + "/x", "one").ok());
  ASSERT_TRUE(write_file_durably(dir + "/x", "two").ok());
  EXPECT_EQ(read_file(dir + "/x").value(), "two");
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.tmp"));
  EXPECT_FALSE(write_file_durably(dir + "/no/such/dir/x", "y").ok());
}

TEST(ConfigHash, Sha256OfKnownInput) {
  // FIPS 180-2 test vector.
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(PlanAdmission, JsonToTomlKeepsTheStructure) {
  const nlohmann::json j = {
      {"name", "x"}, {"dwell_s", 1.5}, {"step", {{{"angles_deg", {{"outer", 1}}}}}}};
  const std::string toml = json_to_toml_text(j);
  EXPECT_NE(toml.find("[[step]]"), std::string::npos) << toml;
  EXPECT_NE(toml.find("dwell_s = 1.5"), std::string::npos) << toml;
  EXPECT_THROW(json_to_toml_text(nlohmann::json::array()), calstand::LocatedError);
}

}  // namespace
}  // namespace calstand::daemon
