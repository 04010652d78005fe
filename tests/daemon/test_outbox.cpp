// The lab outbox in standd.db (storage/outbox.hpp) with a real SQLite file: a finished
// session's row and its message are one transaction, the messages survive a reopen, come out
// oldest first, and one session is one message however often it is put.

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <string>

#include "../common/temp_dir.hpp"
#include "storage/outbox.hpp"
#include "storage/session_store.hpp"

namespace calstand::daemon {
namespace {

SessionRow row(const std::string& id, SessionState state) {
  SessionRow r;
  r.id = id;
  r.state = state;
  r.plan_name = "quick";
  r.created_utc = "2026-12-12T10:00:00Z";
  return r;
}

// A second connection, as another thread or process would have it.
struct RawDb {
  explicit RawDb(const std::string& path) { sqlite3_open(path.c_str(), &db); }
  ~RawDb() { sqlite3_close(db); }
  int exec(const char* sql) { return sqlite3_exec(db, sql, nullptr, nullptr, nullptr); }
  sqlite3* db = nullptr;
};

TEST(Outbox, RowAndMessageAreWrittenTogether) {
  calstand::testing::TempDir dir;
  const std::string path = dir / "standd.db";
  auto store = SessionStore::open(path);
  ASSERT_TRUE(store.ok()) << store.error().message;
  ASSERT_TRUE(store->upsert(row("s1", SessionState::acquiring)).ok());
  ASSERT_TRUE(store->upsert(row("s1", SessionState::done), R"({"id":"s1"})").ok());
  EXPECT_EQ(store->get("s1").value()->state, SessionState::done);
  EXPECT_EQ(store->outbox_depth().value(), 1);

  // The message cannot be written (its table is gone): the row that ends the session must
  // not be written either, or the session would be finished with nobody to send it.
  ASSERT_TRUE(store->upsert(row("s2", SessionState::acquiring)).ok());
  {
    RawDb other(path);
    ASSERT_EQ(other.exec("DROP TABLE lab_outbox;"), SQLITE_OK);
  }
  auto ok = store->upsert(row("s2", SessionState::failed), R"({"id":"s2"})");
  EXPECT_FALSE(ok.ok());
  EXPECT_EQ(store->get("s2").value()->state, SessionState::acquiring);
}

TEST(Outbox, ABusyDatabaseWritesNeitherHalf) {
  calstand::testing::TempDir dir;
  const std::string path = dir / "standd.db";
  auto store = SessionStore::open(path);
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE(store->upsert(row("s1", SessionState::acquiring)).ok());
  RawDb other(path);
  sqlite3_busy_timeout(other.db, 0);
  ASSERT_EQ(other.exec("BEGIN EXCLUSIVE;"), SQLITE_OK);  // holds the write lock
  EXPECT_FALSE(store->upsert(row("s1", SessionState::done), R"({"id":"s1"})").ok());
  ASSERT_EQ(other.exec("COMMIT;"), SQLITE_OK);
  EXPECT_EQ(store->get("s1").value()->state, SessionState::acquiring);
  EXPECT_EQ(store->outbox_depth().value(), 0);
}

TEST(Outbox, SurvivesAReopen) {
  calstand::testing::TempDir dir;
  const std::string path = dir / "standd.db";
  {
    auto store = SessionStore::open(path);
    ASSERT_TRUE(store.ok());
    ASSERT_TRUE(store->upsert(row("s1", SessionState::aborted), R"({"id":"s1"})").ok());
  }
  auto box = Outbox::open(path);
  ASSERT_TRUE(box.ok()) << box.error().message;
  auto m = box->oldest();
  ASSERT_TRUE(m.ok());
  ASSERT_TRUE(m->has_value());
  EXPECT_EQ((*m)->session_id, "s1");
  EXPECT_EQ((*m)->payload, R"({"id":"s1"})");
}

TEST(Outbox, OldestFirstAndFailuresCounted) {
  calstand::testing::TempDir dir;
  const std::string path = dir / "standd.db";
  auto store = SessionStore::open(path);
  ASSERT_TRUE(store.ok());
  // Ids that sort the other way round: the order is that of the puts.
  for (const char* id : {"c", "b", "a"})
    ASSERT_TRUE(
        store->upsert(row(id, SessionState::done), std::string("{\"id\":\"") + id + "\"}").ok());
  auto box = Outbox::open(path);
  ASSERT_TRUE(box.ok());
  auto first = box->oldest().value().value();
  EXPECT_EQ(first.session_id, "c");
  ASSERT_TRUE(box->note_failure(first.seq, "connection refused").ok());
  auto again = box->oldest().value().value();
  EXPECT_EQ(again.session_id, "c");  // a failure keeps its place
  EXPECT_EQ(again.attempts, 1);
  EXPECT_EQ(again.last_error, "connection refused");
  std::string order;
  while (auto m = box->oldest().value()) {
    order += m->session_id;
    ASSERT_TRUE(box->remove(m->seq).ok());
  }
  EXPECT_EQ(order, "cba");
  EXPECT_EQ(store->outbox_depth().value(), 0);
}

// A message the database keeps refusing goes behind the others, so that the sessions after it
// still arrive; it stays in the outbox and is tried again after them.
TEST(Outbox, ARefusedMessageDoesNotHoldUpTheOthers) {
  calstand::testing::TempDir dir;
  const std::string path = dir / "standd.db";
  auto store = SessionStore::open(path);
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE(store->upsert(row("bad", SessionState::done), "{}").ok());
  ASSERT_TRUE(store->upsert(row("good", SessionState::done), "{}").ok());
  auto box = Outbox::open(path);
  ASSERT_TRUE(box.ok());
  for (int i = 1; i < Outbox::kAttemptsBeforeLast; ++i) {
    auto m = box->oldest().value().value();
    ASSERT_EQ(m.session_id, "bad") << "after " << i - 1 << " refusals";
    ASSERT_TRUE(box->note_failure(m.seq, "invalid input syntax").ok());
  }
  ASSERT_TRUE(box->note_failure(box->oldest().value().value().seq, "invalid input syntax").ok());
  auto next = box->oldest().value().value();
  EXPECT_EQ(next.session_id, "good");
  ASSERT_TRUE(box->remove(next.seq).ok());
  EXPECT_EQ(box->oldest().value().value().session_id, "bad");
}

TEST(Outbox, OneMessagePerSessionAndTheNewestWins) {
  calstand::testing::TempDir dir;
  const std::string path = dir / "standd.db";
  auto store = SessionStore::open(path);
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE(store->upsert(row("s1", SessionState::done), R"({"v":1})").ok());
  auto box = Outbox::open(path);
  ASSERT_TRUE(box.ok());
  const OutboxMessage sending = box->oldest().value().value();  // a sender has taken v1
  ASSERT_TRUE(store->upsert(row("s2", SessionState::done), R"({"v":"other"})").ok());
  ASSERT_TRUE(store->upsert(row("s1", SessionState::done), R"({"v":2})").ok());  // put again
  EXPECT_EQ(store->outbox_depth().value(), 2);
  // v1 delivered: removing it must not remove v2, which the database has not seen yet.
  ASSERT_TRUE(box->remove(sending.seq).ok());
  auto next = box->oldest().value().value();
  EXPECT_EQ(next.session_id, "s2");
  ASSERT_TRUE(box->remove(next.seq).ok());
  auto last = box->oldest().value().value();
  EXPECT_EQ(last.session_id, "s1");
  EXPECT_EQ(last.payload, R"({"v":2})");
  EXPECT_GT(last.seq, sending.seq);
}

}  // namespace
}  // namespace calstand::daemon
