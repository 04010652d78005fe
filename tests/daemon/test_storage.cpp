// The session index (SQLite) and the durable session directory.

#include <gtest/gtest.h>

#include <filesystem>

#include "common/durable_file.hpp"
#include "common/located_error.hpp"
#include "common/read_file.hpp"
#include "rig.hpp"
#include "session/plan_admission.hpp"
#include "storage/config_hash.hpp"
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
