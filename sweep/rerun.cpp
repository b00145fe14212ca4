#include "sweep/rerun.hpp"

#include "sweep/runner.hpp"
#include "sweep/store.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <set>
#include <unistd.h>

namespace rubble::sweep {

void rerun_ids_check(const Campaign& c, const RunOptions& opt) {
  std::set<std::string> in_campaign;
  for (const auto& k : c.cases) in_campaign.insert(k.id);
  for (const auto& id : opt.rerun)
    if (!in_campaign.count(id))
      throw ConfigError(
          fmt::format("--rerun {}: not a case of campaign '{}' (`rubble run {} --dry-run` lists "
                      "them)",
                      id.substr(0, 64), c.name, c.source));
}

int campaign_rerun_prepare(const Campaign& c, const RunOptions& opt, std::ostream& out) {
  if (opt.rerun.empty() && !opt.rerun_failed) return 0;
  rerun_ids_check(c, opt);
  // The runner's lock (on the database file itself, as the runner takes it): resetting cases under a running
  // campaign would hand them out twice.
  struct Unlock {
    int fd;
    ~Unlock() { ::close(fd); }
  } unlock{db_lock_take(opt.db)};

  auto store = Store::open(opt.db);
  const auto states = store.case_statuses(c.name);
  std::set<std::string> in_campaign;
  for (const auto& k : c.cases) in_campaign.insert(k.id);
  std::vector<std::string> ids = opt.rerun;
  if (opt.rerun_failed)
    for (const auto& [id, st] : states)
      if (st.state == "failed" && in_campaign.count(id)) ids.push_back(id);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  for (const auto& id : ids) {
    if (states.count(id)) store.case_reset(id);
    std::error_code ec;
    std::filesystem::remove(case_dir(opt.db, id) / "result.json", ec);
    out << fmt::format("rerun {}: reset to pending\n", id);
  }
  return static_cast<int>(ids.size());
}

} // namespace rubble::sweep
