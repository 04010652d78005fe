// Storage faults and damaged files (issue 11), on the real engine (StanddBackend, TableWorker,
// SessionRunner) with the fake stand: a disk that fills or fails during a session, a refused
// POST, the 507 below min_free_mb, a shutdown while a record waits for space, damaged records
// at startup, and the two engine races of the code review (busy_ after the end event, a stale
// IMU error). Real disk-full cases run on a small tmpfs mounted here (root in a container that
// allows it); where mounting is impossible they are skipped with the reason, and the same paths
// are still covered through durable_file's fault seam (set_write_fault_for_testing).

#include <gtest/gtest.h>
#include <sys/mount.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "common/durable_file.hpp"
#include "daemon/sample_buffer.hpp"
#include "rig.hpp"

namespace calstand::daemon::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string quick_plan(const std::string& name, int steps = 12) {
  std::string p =
      "name = \"" + name + "\"\nsettle_s = 0.05\ndwell_s = 0.3\ncalibrate = [\"accelerometer\"]\n";
  int n = 0;
  for (double outer : {0.0, 90.0, 180.0, -90.0})
    for (double inner : {30.0, 150.0, -90.0})
      if (n++ < steps)
        p += "[[step]]\nangles_deg = {outer = " + std::to_string(outer) +
             ", inner = " + std::to_string(inner) + "}\n";
  return p;
}

std::vector<std::string> temporary_files(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().extension() == ".tmp") out.push_back(e.path().string());
  return out;
}

// The index as another reader sees it (a second SQLite connection, as after a restart).
std::optional<SessionRow> indexed(const std::string& state_dir, const std::string& id) {
  auto store = SessionStore::open(state_dir + "/standd.db");
  if (!store) return std::nullopt;
  auto row = store->get(id);
  return row ? *row : std::nullopt;
}

json record_of(const std::string& session_dir) {
  std::ifstream in(session_dir + "/record.json");
  if (!in) return nullptr;
  return json::parse(in, nullptr, false);
}

// Removes the write-fault seam whatever the test's outcome.
struct FaultSeam {
  explicit FaultSeam(WriteFault f) { set_write_fault_for_testing(std::move(f)); }
  ~FaultSeam() { set_write_fault_for_testing({}); }
};

bool run_io_until(Rig& rig, const std::function<bool()>& done, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done() && std::chrono::steady_clock::now() < end)
    rig.io_.run_for(std::chrono::milliseconds(20));
  return done();
}

TEST(StorageFaults, AnIoErrorFailsTheSessionNamingTheFileAndLeavesNoTemporaryFile) {
  Rig rig;
  rig.write_plan("q", quick_plan("q"));
  FaultSeam seam([](const std::string& p) { return p.ends_with("samples/002.npy.tmp") ? EIO : 0; });
  const std::string id = rig.create({{"plan", "q"}});
  const auto j = rig.run_to_end(id);
  EXPECT_EQ(j["state"], "failed") << j.dump();
  EXPECT_EQ(j["step"], 2);
  const std::string error = j["error"];
  EXPECT_NE(error.find("002.npy.tmp: Input/output error"), std::string::npos) << error;
  EXPECT_EQ(temporary_files(rig.state_dir_), std::vector<std::string>{});
  const json rec = record_of(rig.session_path(id));
  EXPECT_EQ(rec["outcome"], "error") << rec.dump();
  EXPECT_EQ(rec["reason"], error);
  const auto row = indexed(rig.state_dir_, id);
  ASSERT_TRUE(row);
  EXPECT_EQ(row->state, SessionState::failed);
  EXPECT_EQ(row->error, error);
}

TEST(StorageFaults, WithTheDiskFullTheRecordIsKeptAndWrittenOnceSpaceReturns) {
  Rig rig;
  rig.write_plan("q", quick_plan("q"));
  std::atomic<bool> full{false};
  FaultSeam seam([&](const std::string&) { return full ? ENOSPC : 0; });
  const std::string id = rig.create({{"plan", "q"}});
  rig.run_until(id, [](const json& s) { return s["step"] >= 1; });
  full = true;
  const auto j = rig.run_to_end(id);
  ASSERT_EQ(j["state"], "failed") << j.dump();
  EXPECT_NE(j["error"].get<std::string>().find("No space left on device"), std::string::npos)
      << j.dump();
  EXPECT_FALSE(fs::exists(rig.session_path(id) + "/record.json"));
  EXPECT_EQ(temporary_files(rig.state_dir_), std::vector<std::string>{});
  // Still full: POST is refused (507) and leaves nothing behind.
  rig.cfg_.daemon.min_free_mb = 0;  // the refusal must come from the write itself here
  const ApiReply refused = rig.backend_->create_session({{"plan", "q"}});
  EXPECT_EQ(refused.status, 507) << refused.body;
  EXPECT_EQ(
      std::distance(fs::directory_iterator(rig.state_dir_ + "/sessions"), fs::directory_iterator{}),
      1);
  full = false;
  ASSERT_TRUE(run_io_until(
      rig, [&] { return fs::exists(rig.session_path(id) + "/record.json"); }, 10.0))
      << "record.json was never written after space returned";
  const json rec = record_of(rig.session_path(id));
  EXPECT_EQ(rec["outcome"], "error");
  EXPECT_EQ(rec["reason"], j["error"]);
}

TEST(StorageFaults, ARecordWaitingForSpaceIsWrittenAtShutdown) {
  std::string id;
  std::atomic<bool> full{false};
  FaultSeam seam(
      [&](const std::string& p) { return full && p.ends_with("record.json.tmp") ? ENOSPC : 0; });
  Rig rig;
  rig.write_plan("q", quick_plan("q"));
  id = rig.create({{"plan", "q"}});
  rig.run_until(id, [](const json& s) { return s["step"] >= 1; });
  rig.backend_->session_action(id, "abort");
  full = true;
  ASSERT_EQ(rig.run_to_end(id)["state"], "aborted");
  rig.shutdown();  // the retry never succeeds while the disk is full
  EXPECT_FALSE(fs::exists(rig.session_path(id) + "/record.json"));
  full = false;
  rig.backend_.reset();  // standd's exit: one last try
  EXPECT_EQ(record_of(rig.session_path(id))["outcome"], "aborted");
}

TEST(StorageFaults, ARefusedPostLeavesNoDirectoryAndNoRow) {
  Rig rig;
  rig.write_plan("q", quick_plan("q"));
  for (const int err : {EIO, ENOSPC}) {
    FaultSeam seam([err](const std::string& p) { return p.ends_with("plan.toml.tmp") ? err : 0; });
    const ApiReply r = rig.backend_->create_session({{"plan", "q"}});
    EXPECT_EQ(r.status, err == ENOSPC ? 507 : 503) << r.body;
    EXPECT_NE(r.body.find(std::strerror(err)), std::string::npos) << r.body;
    EXPECT_TRUE(fs::is_empty(rig.state_dir_ + "/sessions")) << "a refused POST left a directory";
    EXPECT_EQ(json::parse(rig.backend_->list_sessions().body)["sessions"].size(), 0u);
    EXPECT_TRUE(SessionStore::open(rig.state_dir_ + "/standd.db")->list()->empty());
  }
  // And the stand is free: the next POST runs.
  const std::string id = rig.create({{"plan", "q"}});
  EXPECT_EQ(rig.run_to_end(id)["state"], "done");
}

TEST(StorageFaults, PostIsRefusedWith507BelowMinFreeMb) {
  Rig rig;
  rig.write_plan("q", quick_plan("q"));
  rig.cfg_.daemon.min_free_mb = int64_t{1} << 30;  // 1 PB: more than this disk has
  const ApiReply r = rig.backend_->create_session({{"plan", "q"}});
  EXPECT_EQ(r.status, 507) << r.body;
  EXPECT_NE(r.body.find("below min_free_mb = 1073741824"), std::string::npos) << r.body;
  EXPECT_TRUE(fs::is_empty(rig.state_dir_ + "/sessions"));
  rig.cfg_.daemon.min_free_mb = 0;  // 0: no check
  EXPECT_EQ(rig.backend_->create_session({{"plan", "q"}}).status, 201);
}

// ---- a real full disk: a small tmpfs ----

class Tmpfs {
 public:
  explicit Tmpfs(const std::string& size) : dir_(Rig::make_temp_dir()) {
    if (::mount("tmpfs", dir_.c_str(), "tmpfs", 0, ("size=" + size + ",mode=0700").c_str()) != 0)
      why_not_ = std::string("cannot mount a tmpfs here (") + std::strerror(errno) + ")";
  }
  ~Tmpfs() {
    if (why_not_.empty()) ::umount2(dir_.c_str(), MNT_DETACH);
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  const std::string& why_not() const { return why_not_; }
  const std::string& dir() const { return dir_; }
  // Writes a file until the file system is full; returns its path.
  std::string fill() const {
    const std::string path = dir_ + "/filler";
    std::ofstream out(path, std::ios::binary);
    const std::string block(64 * 1024, 'f');
    while (out.write(block.data(), static_cast<std::streamsize>(block.size()))) {
    }
    return path;
  }

 private:
  std::string dir_;
  std::string why_not_;
};

TEST(StorageFaults, ADiskThatFillsDuringASessionOnARealTmpfs) {
  Tmpfs disk("6m");
  if (!disk.why_not().empty()) GTEST_SKIP() << disk.why_not();
  std::string id;
  {
    Rig rig({}, {}, default_truth(), disk.dir() + "/state");
    rig.cfg_.daemon.min_free_mb = 1;
    rig.write_plan("q", quick_plan("q"));
    id = rig.create({{"plan", "q"}});
    rig.run_until(id, [](const json& s) { return s["step"] >= 1; });
    const std::string filler = disk.fill();
    const auto j = rig.run_to_end(id);
    ASSERT_EQ(j["state"], "failed") << j.dump();
    EXPECT_NE(j["error"].get<std::string>().find("No space left on device"), std::string::npos)
        << j.dump();
    EXPECT_EQ(temporary_files(rig.state_dir_), std::vector<std::string>{});
    EXPECT_EQ(rig.backend_->create_session({{"plan", "q"}}).status, 507);
    EXPECT_EQ(json::parse(rig.backend_->health().body)["status"], "ok");
    fs::remove(filler);
    // Space is back: the index and record.json catch up without a restart.
    ASSERT_TRUE(run_io_until(
        rig,
        [&] {
          const auto row = indexed(rig.state_dir_, id);
          return row && row->state == SessionState::failed &&
                 fs::exists(rig.session_path(id) + "/record.json");
        },
        15.0))
        << "the failure never reached the index and record.json";
    EXPECT_EQ(indexed(rig.state_dir_, id)->error, j["error"]);
    EXPECT_EQ(record_of(rig.session_path(id))["outcome"], "error");
    const std::string next = rig.create({{"plan", "q"}});
    EXPECT_EQ(rig.run_to_end(next)["state"], "done");
  }
  // After a restart the failed session still reads failed.
  Rig again({}, {}, default_truth(), disk.dir() + "/state");
  EXPECT_EQ(again.session(id)["state"], "failed");
}

TEST(StorageFaults, APostRefusedByAFullTmpfsLeavesNothingBehind) {
  Tmpfs disk("2m");
  if (!disk.why_not().empty()) GTEST_SKIP() << disk.why_not();
  Rig rig({}, {}, default_truth(), disk.dir() + "/state");
  rig.cfg_.daemon.min_free_mb = 0;  // let the write itself meet the full disk
  rig.write_plan("q", quick_plan("q"));
  const std::string filler = disk.fill();
  const ApiReply r = rig.backend_->create_session({{"plan", "q"}});
  EXPECT_EQ(r.status, 507) << r.body;
  EXPECT_TRUE(fs::is_empty(rig.state_dir_ + "/sessions")) << "an orphan session directory";
  EXPECT_EQ(temporary_files(rig.state_dir_), std::vector<std::string>{});
  fs::remove(filler);
  EXPECT_EQ(rig.backend_->create_session({{"plan", "q"}}).status, 201);
}

// ---- startup with damaged files ----

void seed(const std::string& state_dir, const std::string& id, SessionState state,
          const std::map<std::string, std::string>& files) {
  auto store = SessionStore::open(state_dir + "/standd.db");
  SessionRow row;
  row.id = id;
  row.state = state;
  row.steps = 12;
  row.plan_name = "q";
  row.created_utc = "2026-12-12T10:00:0" + id + "Z";
  ASSERT_TRUE(store->upsert(row).ok());
  fs::create_directories(state_dir + "/sessions/" + id + "/samples");
  for (const auto& [name, text] : files)
    std::ofstream(state_dir + "/sessions/" + id + "/" + name) << text;
}

TEST(Recovery, DamagedRecordsAreListedAndTheRestLoad) {
  const std::string dir = Rig::make_temp_dir();
  fs::create_directories(dir + "/sessions");
  seed(dir, "1", SessionState::acquiring,
       {{"record.json", R"({"outcome": "error", "reason": 42})"}});
  seed(dir, "2", SessionState::done, {{"record.json", "{\"outcome\": \"pass\", "}});
  seed(dir, "3", SessionState::moving, {{"positions.csv", "index,kind\nnot,a,row\n"}});
  seed(dir, "4", SessionState::acquiring,
       {{"record.json", R"({"outcome": "pass", "reason": ""})"}});
  seed(dir, "5", SessionState::settling,
       {{"positions.csv.tmp", "half"}, {"samples/001.npy.tmp", "half"}, {"record.json", "[1, 2]"}});
  std::unique_ptr<Rig> rig;
  ASSERT_NO_THROW(rig = std::make_unique<Rig>(drivers::FakeTableFaults{}, drivers::FakeImuOptions{},
                                              default_truth(), dir));
  const json list = json::parse(rig->backend_->list_sessions().body)["sessions"];
  ASSERT_EQ(list.size(), 5u);
  std::map<std::string, json> by_id;
  for (const auto& s : list) by_id[s["id"]] = s;
  EXPECT_EQ(by_id["1"]["state"], "interrupted");
  EXPECT_EQ(by_id["1"]["damaged"], "record.json: reason is a number, expected a string");
  EXPECT_EQ(by_id["2"]["state"], "done");
  EXPECT_EQ(by_id["2"]["damaged"], "record.json: not valid JSON");
  EXPECT_EQ(by_id["3"]["state"], "interrupted");
  EXPECT_NE(by_id["3"].value("damaged", "").find("positions.csv"), std::string::npos)
      << by_id["3"].dump();
  EXPECT_EQ(by_id["4"]["state"], "done");
  EXPECT_FALSE(by_id["4"].contains("damaged"));
  EXPECT_EQ(by_id["5"]["damaged"], "record.json: a JSON array, expected an object");
  EXPECT_EQ(temporary_files(dir), std::vector<std::string>{});
  // Damaged records do not make the daemon unready: once the table and the IMU are up (the
  // readiness rule), health is ok.
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (rig->backend_->health().status != 200 && std::chrono::steady_clock::now() < end)
    rig->io_.run_for(std::chrono::milliseconds(20));
  EXPECT_EQ(json::parse(rig->backend_->health().body)["status"], "ok")
      << rig->backend_->health().body;
}

// ---- the engine races of the code review ----

TEST(EngineRaces, APostRightAfterTheEndEventIsNotBusy) {
  Rig rig;
  rig.write_plan("q", quick_plan("q", 9));
  // The table thread is descheduled right after it posts the final update (a loaded host):
  // the io thread sends `end` and the client POSTs before the table thread runs again.
  rig.after_post = [](const SessionUpdate& u) {
    if (is_terminal(u.state)) std::this_thread::sleep_for(std::chrono::milliseconds(400));
  };
  const std::string id = rig.create({{"plan", "q"}});
  bool ended = false;
  ApiReply error;
  auto sub = rig.backend_->subscribe_events(
      id, std::nullopt,
      [&](std::uint64_t, const std::string& event, const json&) {
        if (event == "end") ended = true;
        return true;
      },
      error);
  ASSERT_TRUE(sub);
  ASSERT_TRUE(run_io_until(
      rig, [&] { return ended; }, 90.0));
  const ApiReply next = rig.backend_->create_session({{"plan", "q"}});
  EXPECT_EQ(next.status, 201) << next.body;
}

TEST(EngineRaces, AnImuErrorIsClearedWhenSamplesFlowAgain) {
  SampleBuffer buffer;
  drivers::ImuSample s;
  s.t_ns = 1'000'000;
  buffer.push(s);
  buffer.report_error("slcan /dev/ttyUSB0: read: Input/output error");
  EXPECT_EQ(buffer.last_error(), "slcan /dev/ttyUSB0: read: Input/output error");
  s.t_ns = 2'000'000;
  buffer.push(s);  // the adapter was reopened and delivers again
  EXPECT_EQ(buffer.last_error(), std::nullopt);
}

}  // namespace
}  // namespace calstand::daemon::testing
