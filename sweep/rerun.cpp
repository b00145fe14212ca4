#include "sweep/rerun.hpp"

#include "solver/core/simd_target.hpp"
#include "sweep/runner.hpp"
#include "sweep/search.hpp"
#include "sweep/store.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <set>
#include <unistd.h>

namespace rubble::sweep {

void rerun_ids_check(const Campaign& c, const RunOptions& opt) {
  std::set<std::string> in_campaign;
  for (const auto& k : c.cases) in_campaign.insert(k.id);
  // A search's cases are the campaign's too (its stored ones, which --dry-run lists).
  if (!opt.rerun.empty() && !c.searches.empty() && std::filesystem::exists(opt.db))
    for (const auto& rows : search_cases_stored(c, Store::open(opt.db, true)))
      for (const auto& r : rows) in_campaign.insert(r.case_id);
  for (const auto& id : opt.rerun)
    if (!in_campaign.count(id))
      throw ConfigError(
          fmt::format("--rerun {}: not a case of campaign '{}' (`rubble run {} --dry-run` lists "
                      "them)",
                      id.substr(0, 64), c.name, c.source));
}

namespace {

// Back to pending under the runner's lock (on the database file itself, as the runner takes it): resetting
// cases under a running campaign would hand them out twice. Their result.json goes too, so the next run
// solves them instead of recovering them.
void cases_reset(const std::filesystem::path& db, const std::vector<std::string>& ids,
                 const std::map<std::string, Store::CaseStatus>& states, Store& store, std::ostream& out) {
  for (const auto& id : ids) {
    if (states.count(id))
      case_rerun_reset(db, store, id);
    else {
      std::error_code ec; // not in the database: a result.json left in its folder only
      std::filesystem::remove(case_dir(db, id) / "result.json", ec);
    }
    out << fmt::format("rerun {}: reset to pending\n", id);
  }
}

struct Unlock {
  int fd;
  ~Unlock() { ::close(fd); }
};

} // namespace

int campaign_rerun_prepare(const Campaign& c, const RunOptions& opt, std::ostream& out) {
  if (opt.rerun.empty() && !opt.rerun_failed) return 0;
  rerun_ids_check(c, opt);
  const Unlock unlock{db_lock_take(opt.db)};
  auto store = Store::open(opt.db);
  const auto states = store.case_statuses(c.name);
  std::set<std::string> in_campaign;
  for (const auto& k : c.cases) in_campaign.insert(k.id);
  for (const auto& rows : search_cases_stored(c, store))
    for (const auto& r : rows) in_campaign.insert(r.case_id);
  std::vector<std::string> ids = opt.rerun;
  if (opt.rerun_failed)
    for (const auto& [id, st] : states)
      if (st.state == "failed" && in_campaign.count(id)) ids.push_back(id);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  // Nothing is reset when the run is going to refuse (cases of another SIMD target, without the flag).
  if (!opt.rerun_other_target)
    if (const auto o = other_target_done(c, store); !o.ids.empty())
      throw other_target_error(opt, c.name, o.ids.size(), o.targets);
  cases_reset(opt.db, ids, states, store, out);
  return static_cast<int>(ids.size());
}

OtherTargetDone other_target_done(const Campaign& c, const Store& store) {
  OtherTargetDone o;
  const auto all = store.case_statuses(), linked = store.case_statuses(c.name);
  std::set<std::string> ids;
  for (const auto& k : c.cases) ids.insert(k.id);
  for (const auto& [id, _] : linked) ids.insert(id);
  for (const auto& id : ids) {
    const auto it = all.find(id);
    if (it == all.end() || it->second.state != "done" || !simd_target_other(it->second.simd_target)) continue;
    o.ids.push_back(id);
    o.targets.insert(it->second.simd_target);
  }
  return o;
}

ConfigError other_target_error(const RunOptions& opt, const std::string& campaign, std::size_t n,
                               const std::set<std::string>& targets) {
  // RUBBLE_SIMD names a target this CPU runs, and an unset RUBBLE_SIMD gives the CPU's best: the advice is
  // to name their target if it is one of those, else to solve the cases again.
  const auto available = simd::targets_of_cpu();
  const bool runnable = targets.size() == 1 &&
                        std::find(available.begin(), available.end(), *targets.begin()) != available.end();
  const bool best = runnable && *targets.begin() == available.front();
  const std::string advice =
      best       ? fmt::format("Unset RUBBLE_SIMD (this CPU's best is {}) to go on with their target, or ",
                               *targets.begin())
      : runnable ? fmt::format("Run with RUBBLE_SIMD={} to go on with their target, or ", *targets.begin())
                 : std::string("This CPU cannot run their target (or they are several): ");
  return ConfigError(fmt::format(
      "{}: {} done case(s) of campaign '{}' ran on SIMD target {} and this run uses {}: their piles and "
      "rounding differ from the ones built here, so counting them as done would mix two sets of piles under "
      "one case id (docs/sweep.md, \"SIMD targets\"). {}add --rerun-other-target to solve them again here "
      "(their results are replaced)",
      opt.db.string(), n, campaign, fmt::join(targets, ", "), simd::target_name(), advice));
}

void other_target_resolve(const Campaign& c, const RunOptions& opt, Store& store, std::ostream& out) {
  const auto o = other_target_done(c, store);
  if (o.ids.empty()) return;
  const std::string here = simd::target_name();
  if (!opt.rerun_other_target) throw other_target_error(opt, c.name, o.ids.size(), o.targets);
  out << fmt::format("campaign '{}': {} done case(s) ran on SIMD target {}, this machine runs {}: solving "
                     "them again (--rerun-other-target)\n",
                     c.name, o.ids.size(), fmt::join(o.targets, ", "), here);
  cases_reset(opt.db, o.ids, store.case_statuses(), store, out);
}

} // namespace rubble::sweep
