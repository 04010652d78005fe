#pragma once
// The shipped and local plans a request names: NAME.toml in the first of daemon.plans_dirs
// that has it. Names are [A-Za-z0-9_.-]+ without "..", so a request cannot reach outside those
// folders; a file over the plan size bound is refused unread. What the text means is
// session/plan_admission.hpp's business: this file only finds and reads it.

#include <optional>
#include <string>
#include <vector>

#include "session/plan_admission.hpp"

namespace calstand::daemon {

struct PlanFile {
  std::string path;  // the file found, as the plan's source name in its errors
  std::string text;
  std::optional<Refusal> refusal;  // 400 bad name, 404 none, 422 too big, 500 unreadable
};

PlanFile read_named_plan(const std::string& name, const std::vector<std::string>& plans_dirs);

// The names (file names without .toml) of every *.toml in plans_dirs, as read now (a plan
// dropped in after start is listed), sorted, each once: read_named_plan takes the first
// folder's. A folder that is missing or unreadable lists nothing.
std::vector<std::string> list_plan_names(const std::vector<std::string>& plans_dirs);

}  // namespace calstand::daemon
