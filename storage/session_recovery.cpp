#include "storage/session_recovery.hpp"

#include <spdlog/spdlog.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "storage/session_dir.hpp"

namespace calstand::daemon {

namespace {

namespace fs = std::filesystem;

void remove_temporary_files(const std::string& dir) {
  std::error_code ec;
  for (const std::string& d : {dir, dir + "/samples"}) {
    for (fs::directory_iterator it(d, ec), end; !ec && it != end; it.increment(ec)) {
      if (it->path().extension() != ".tmp") continue;
      std::error_code rm;
      if (fs::remove(it->path(), rm))
        spdlog::info("removed unfinished write {}", it->path().string());
    }
    ec.clear();
  }
}

}  // namespace

RecordOutcome read_record_outcome(const std::string& text) {
  const auto doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded()) return {"", "", "not valid JSON"};
  if (!doc.is_object())
    return {"", "", std::string("a JSON ") + doc.type_name() + ", expected an object"};
  const auto outcome = doc.find("outcome");
  if (outcome == doc.end() || !outcome->is_string()) return {"", "", "no outcome string"};
  const std::string o = outcome->get<std::string>();
  if (o != "pass" && o != "fail" && o != "error" && o != "aborted")
    return {"", "", "outcome \"" + o.substr(0, 40) + "\" is not pass, fail, error or aborted"};
  const auto reason = doc.find("reason");
  if (reason != doc.end() && !reason->is_string())
    return {"", "", std::string("reason is a ") + reason->type_name() + ", expected a string"};
  return {o, reason == doc.end() ? "" : reason->get<std::string>(), ""};
}

RecoveredSession recover_session(const SessionRow& indexed, const std::string& state_dir) {
  RecoveredSession out{indexed, "", false};
  SessionRow& row = out.row;
  SessionDir dir(SessionDir::path_for(state_dir, row.id));
  try {
    remove_temporary_files(dir.path());
    RecordOutcome record;
    if (dir.exists("record.json")) {
      auto text = dir.read("record.json");
      record = text ? read_record_outcome(*text) : RecordOutcome{"", "", text.error().message};
      if (!record.damage.empty()) out.damaged = "record.json: " + record.damage;
    }
    if (is_terminal(row.state)) return out;
    auto positions = dir.read_positions();
    if (positions) {
      row.step = static_cast<int>(positions->size());
    } else {
      out.damaged += (out.damaged.empty() ? "" : "; ") + positions.error().message;
    }
    if (record.outcome == "pass" || record.outcome == "fail") {
      row.state = SessionState::done;
      row.summary_json =
          nlohmann::json{{"outcome", record.outcome}, {"reason", record.reason}}.dump();
    } else if (record.outcome == "aborted") {
      row.state = SessionState::aborted;
    } else if (record.outcome == "error") {
      row.state = SessionState::failed;
      row.error = record.reason;
    } else {
      row.state = SessionState::interrupted;
      row.error = "standd stopped during the session; finished steps are kept, resume continues";
    }
  } catch (const std::exception& e) {
    // Whatever the files hold, the session is listed and the others load.
    out.damaged += (out.damaged.empty() ? "" : "; ") + std::string(e.what());
    if (!is_terminal(row.state)) row.state = SessionState::interrupted;
  }
  out.changed = !is_terminal(indexed.state);
  return out;
}

}  // namespace calstand::daemon
