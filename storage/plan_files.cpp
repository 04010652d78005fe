#include "storage/plan_files.hpp"

#include <filesystem>
#include <regex>
#include <set>

#include "common/read_file.hpp"
#include "planning/plan_limits.hpp"

namespace calstand::daemon {

namespace {

bool safe_plan_name(const std::string& name) {
  static const std::regex re("[A-Za-z0-9_.-]+");
  return std::regex_match(name, re) && name.find("..") == std::string::npos;
}

}  // namespace

PlanFile read_named_plan(const std::string& name, const std::vector<std::string>& plans_dirs) {
  PlanFile f;
  if (!safe_plan_name(name)) {
    f.refusal = Refusal{400, "plan: not a plan name: " + name};
    return f;
  }
  for (const auto& dir : plans_dirs) {
    f.path = (std::filesystem::path(dir) / (name + ".toml")).string();
    if (!std::filesystem::exists(f.path)) continue;
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(f.path, ec);
    if (!ec) {
      if (auto too_big = plans::check_plan_size(bytes, f.path)) {
        f.refusal = Refusal{422, too_big->what()};
        return f;
      }
    }
    auto text = read_file(f.path);
    if (!text)
      f.refusal = Refusal{500, text.error().message};
    else
      f.text = std::move(*text);
    return f;
  }
  f.path.clear();
  f.refusal = Refusal{404, "plan: no plan named " + name + " in plans_dirs"};
  return f;
}

std::vector<std::string> list_plan_names(const std::vector<std::string>& plans_dirs) {
  std::set<std::string> names;
  for (const auto& dir : plans_dirs) {
    std::error_code ec;
    for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      const std::filesystem::path& p = it->path();
      if (p.extension() == ".toml" && !p.stem().empty()) names.insert(p.stem().string());
    }
  }
  return {names.begin(), names.end()};
}

}  // namespace calstand::daemon
