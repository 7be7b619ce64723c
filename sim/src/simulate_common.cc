// See simulate_common.h. Moved here unchanged from sim/src/simulate.cc, where
// sim/src/firmware_loop.cc had a copy.
#include "simulate_common.h"

#include "peeploc/sim/scenario_loader.h"

#include <cstdio>
#include <utility>

#include <algorithm>

namespace peeploc::sim::internal {

Result<std::vector<int32_t>> DeviceIndices(const Scenario& scenario,
                                           const std::vector<std::string>& names,
                                           const std::vector<std::string>& listed,
                                           const char* key) {
  std::vector<std::string> wanted = listed;
  if (wanted.empty()) wanted.push_back(kDefaultDevice);
  std::vector<int32_t> out;
  for (const std::string& name : wanted) {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) {
      return Error{scenario.source_file, 0, 0, key, "unknown client model '" + name + "'"};
    }
    out.push_back(static_cast<int32_t>(it - names.begin()));
  }
  return out;
}

int32_t PickDevice(const std::vector<int32_t>& devices, uint64_t seed, EntityKind kind,
                   uint64_t id) {
  if (devices.size() == 1) return devices[0];
  RandomStream rng(seed, kind, id, Purpose::kDevice);
  return devices[rng.UniformInt(devices.size())];
}

Vec2 DrawTestPoint(const Building& building, RandomStream& rng, int32_t floor) {
  const std::vector<Region>& regions = building.RegionsOfFloor(floor);
  double total = 0.0;
  for (const Region& r : regions) {
    total += std::max(0.0, r.rect.width_m()) * std::max(0.0, r.rect.height_m());
  }
  if (regions.empty() || total <= 0.0) {
    const Rect& o = building.outline;
    return {rng.Uniform(o.min.x, o.max.x), rng.Uniform(o.min.y, o.max.y)};
  }
  double pick = rng.Uniform() * total;
  const Region* chosen = &regions.back();
  for (const Region& r : regions) {
    const double area = std::max(0.0, r.rect.width_m()) * std::max(0.0, r.rect.height_m());
    if (pick < area) {
      chosen = &r;
      break;
    }
    pick -= area;
  }
  const Rect& rect = chosen->rect;
  const double inset_x = std::min(kTestPointInset_m, 0.5 * rect.width_m());
  const double inset_y = std::min(kTestPointInset_m, 0.5 * rect.height_m());
  return {rng.Uniform(rect.min.x + inset_x, rect.max.x - inset_x),
          rng.Uniform(rect.min.y + inset_y, rect.max.y - inset_y)};
}

Result<ClientDevices> ResolveClientDevices(const Scenario& scenario) {
  ClientDevices devices;
  for (const auto& [name, model] : scenario.client_models) {
    devices.names.push_back(name);
    devices.offsets_ns.push_back(model.offset_ns);
  }
  auto crowd = DeviceIndices(scenario, devices.names, scenario.client.crowd_devices,
                             "client.crowd_devices");
  if (!crowd.ok()) return crowd.error();
  auto test = DeviceIndices(scenario, devices.names, scenario.client.test_devices,
                            "client.test_devices");
  if (!test.ok()) return test.error();
  devices.crowd = std::move(crowd).value();
  devices.test = std::move(test).value();
  return devices;
}

Status BuildWorld(const Scenario& scenario, uint64_t seed, World* world) {
  if (Status valid = ValidateScenario(scenario); !valid.ok()) return valid.error();
  Result<Building> building = BuildBuilding(scenario);
  if (!building.ok()) return building.error();
  world->building = std::move(building).value();
  Result<std::vector<SimAp>> aps = PlaceAps(scenario, world->building, seed);
  if (!aps.ok()) return aps.error();
  world->aps = std::move(aps).value();
  world->radio.emplace(scenario, world->building.walls, world->aps, seed);
  world->radio->SetFloorWalls(FloorWallsOf(world->building));  // building.floors.layouts
  world->protocol = ProtocolConfig::FromScenario(scenario);
  return Status::Ok();
}

}  // namespace peeploc::sim::internal
