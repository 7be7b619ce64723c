// The AP-change timeline (ap_changes.h).
#include "ap_changes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "peeploc/sim/radio.h"
#include "scenario_schema.h"

namespace peeploc::sim::internal {

Result<ApTimeline> ApTimeline::Build(const Scenario& scenario, const World& world, uint64_t seed,
                                     ApChangeTable* table) {
  ApTimeline timeline;
  timeline.states_.push_back(ApState{0, &world.aps, &*world.radio, &world.aps});
  const std::vector<ApChange>& changes = scenario.aps.changes;
  if (changes.empty()) return timeline;
  // Stable: changes after the same walk apply in list order.
  std::vector<size_t> order(changes.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return changes[a].after_walk < changes[b].after_walk;
  });
  std::vector<SimAp> aps = world.aps;
  std::vector<uint8_t> removed(aps.size(), 0);
  for (size_t k = 0; k < order.size();) {
    const int after_walk = changes[order[k]].after_walk;
    for (; k < order.size() && changes[order[k]].after_walk == after_walk; ++k) {
      const size_t i = order[k];
      const ApChange& change = changes[i];
      const std::string key = "aps.changes[" + std::to_string(i) + "]";
      if (change.ap < 0 || static_cast<size_t>(change.ap) >= aps.size()) {
        return KeyError(key + ".ap", "no AP " + std::to_string(change.ap) + " (" +
                                         std::to_string(aps.size()) + " APs placed)");
      }
      SimAp& ap = aps[static_cast<size_t>(change.ap)];
      table->ap.push_back(change.ap);
      table->after_walk.push_back(change.after_walk);
      table->kind.push_back(static_cast<uint8_t>(change.kind));
      table->dx_m.push_back(change.kind == ApChangeKind::kMoved ? change.move_m.x : 0.0);
      table->dy_m.push_back(change.kind == ApChangeKind::kMoved ? change.move_m.y : 0.0);
      switch (change.kind) {
        case ApChangeKind::kMoved: {
          const Vec2 to{ap.position.x + change.move_m.x, ap.position.y + change.move_m.y};
          if (!world.building.outline.Expanded(1e-9).Contains(to)) {
            return KeyError(key + ".move_m", "moves AP " + std::to_string(change.ap) + " to (" +
                                                 FormatNumber(to.x) + ", " + FormatNumber(to.y) +
                                                 "), outside the building outline");
          }
          ap.position = to;
          table->model.push_back(-1);
          table->processing_ns.push_back(std::numeric_limits<double>::quiet_NaN());
          break;
        }
        case ApChangeKind::kReplaced:
          RedrawApDevice(scenario, seed, i, change.replace_with, &ap);
          table->model.push_back(ap.model);
          // An FTM exchange's readings carry no turnaround (Eq. 2): 0, as in /truth/aps.
          table->processing_ns.push_back(IsFtmExchange(scenario.radio.exchange) ? 0.0 : ap.processing_ns);
          break;
        case ApChangeKind::kRemoved:
          removed[static_cast<size_t>(change.ap)] = 1;
          table->model.push_back(-1);
          table->processing_ns.push_back(std::numeric_limits<double>::quiet_NaN());
          break;
      }
    }
    auto owned = std::make_unique<Owned>();
    owned->aps = aps;
    owned->radio_aps = aps;
    for (size_t j = 0; j < aps.size(); ++j) {
      if (removed[j] != 0) owned->radio_aps[j].tx_power_dbm = -std::numeric_limits<double>::infinity();
    }
    owned->radio.emplace(scenario, world.building.walls, owned->radio_aps, seed);
    owned->radio->SetFloorWalls(FloorWallsOf(world.building));  // building.floors.layouts
    timeline.states_.push_back(ApState{after_walk, &owned->radio_aps, &*owned->radio, &owned->aps});
    timeline.owned_.push_back(std::move(owned));
  }
  return timeline;
}

const ApState& ApTimeline::ForWalk(int walk) const {
  // The last state whose first walk is <= walk (state 0 starts at walk 0).
  auto it = std::upper_bound(states_.begin(), states_.end(), walk,
                             [](int w, const ApState& s) { return w < s.first_walk; });
  return *(it - 1);
}

}  // namespace peeploc::sim::internal
