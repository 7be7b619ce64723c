// Multi-floor geometry, slabs, barometer and floor-change detector (equations
// in sim/floors.h).
#include "peeploc/sim/floors.h"

#include <algorithm>
#include <cmath>

namespace peeploc::sim {

int SlabModel::FloorOfZ(double z_m) const {
  if (!(height_m > 0.0)) return 0;
  const double f = std::floor(z_m / height_m);
  return static_cast<int>(std::clamp(f, 0.0, static_cast<double>(count - 1)));
}

int SlabModel::SlabsCrossed(Vec2 a, double za_m, Vec2 b, double zb_m) const {
  if (count <= 1 || za_m == zb_m) return 0;
  const double lo = std::min(za_m, zb_m);
  const double hi = std::max(za_m, zb_m);
  // Only the planes between lo and hi: k from floor(lo / h) + 1 up.
  const int k0 = std::max(1, static_cast<int>(std::floor(lo / height_m)) + 1);
  int n = 0;
  for (int k = k0; k < count; ++k) {
    const double z = static_cast<double>(k) * height_m;
    if (!(z < hi)) break;
    if (!(z > lo)) continue;
    const double t = (z - za_m) / (zb_m - za_m);
    const Vec2 p = a + t * (b - a);
    if (outline.Contains(p) && !InOpening(p)) ++n;
  }
  return n;
}

bool SlabModel::InOpening(Vec2 p) const {
  for (const Rect& r : openings) {
    if (r.Contains(p)) return true;
  }
  return false;
}

Crossings SlabModel::Slabs(int n) const {
  Crossings c;
  if (n <= 0) return c;
  c.count = n;
  c.attenuation_db = loss_db + loss_extra_db * static_cast<double>(n - 1);
  c.excess_delay_ns = excess_delay_ns * static_cast<double>(n);
  c.multipath_excess = multipath_excess * static_cast<double>(n);
  return c;
}

SlabModel MakeSlabModel(const Scenario& scenario) {
  const FloorsConfig& f = scenario.building.floors;
  SlabModel m;
  m.count = std::max(1, f.count);
  m.height_m = f.height_m;
  m.outline = {{0.0, 0.0}, {scenario.building.length_m, scenario.building.width_m}};
  m.loss_db = f.slab_loss_db;
  m.loss_extra_db = f.slab_loss_extra_db;
  for (const FloorLinkConfig& link : f.links) {
    if (link.opening_m > 0.0) {
      const Vec2 half{0.5 * link.opening_m, 0.5 * link.opening_m};
      m.openings.push_back({link.position - half, link.position + half});
    }
  }
  const auto material = scenario.materials.find(f.slab_material);
  if (material != scenario.materials.end()) {
    m.excess_delay_ns = material->second.excess_delay_ns;
    m.multipath_excess = material->second.multipath_excess;
  }
  return m;
}

std::vector<double> SimulateBarometerPa(const BarometerConfig& config,
                                        const std::vector<int64_t>& time_ns,
                                        const std::vector<double>& z_m, RandomStream& rng) {
  std::vector<double> out;
  out.reserve(time_ns.size());
  const double bias_pa = config.bias_sigma_pa * rng.Normal();
  double drift_pa = 0.0;
  for (size_t k = 0; k < time_ns.size(); ++k) {
    if (k > 0) {
      const double dt_s = std::max(0.0, static_cast<double>(time_ns[k] - time_ns[k - 1]) * 1e-9);
      drift_pa += config.drift_pa_per_sqrt_s * std::sqrt(dt_s) * rng.Normal();
    }
    const double noise_pa = config.noise_pa * rng.Normal();
    out.push_back(kGroundPressurePa - kPaPerM * z_m[k] + bias_pa + drift_pa + noise_pa);
  }
  return out;
}

std::vector<int64_t> DetectFloorChanges(const std::vector<double>& height_m, int window,
                                        double threshold_m) {
  std::vector<int64_t> alarms;
  if (window <= 0) return alarms;
  const size_t w = static_cast<size_t>(window);
  const size_t blocks = height_m.size() / w;
  double previous = 0.0;
  for (size_t b = 0; b < blocks; ++b) {
    double sum = 0.0;
    for (size_t i = b * w; i < (b + 1) * w; ++i) sum += height_m[i];
    const double mean = sum / static_cast<double>(w);
    if (b > 0 && std::fabs(mean - previous) > threshold_m) alarms.push_back(static_cast<int64_t>(b));
    previous = mean;
  }
  return alarms;
}

double FloorChangeFalseAlarmProbability(double noise_m, double drift_m_per_sqrt_s, double dt_s,
                                        int window, double threshold_m) {
  const double w = static_cast<double>(window);
  const double q = drift_m_per_sqrt_s * drift_m_per_sqrt_s * dt_s;
  const double var = 2.0 * noise_m * noise_m / w + q * (2.0 * w * w + 1.0) / (3.0 * w);
  if (!(var > 0.0)) return threshold_m < 0.0 ? 1.0 : 0.0;
  return std::erfc(threshold_m / std::sqrt(2.0 * var));
}

std::vector<double> FloorBaseHeights(const SlabModel& slabs) {
  std::vector<double> z;
  for (int f = 0; f < slabs.count; ++f) z.push_back(slabs.FloorBaseZ(f));
  return z;
}

int DrawTestFloor(const SlabModel& slabs, uint64_t seed, uint64_t candidate) {
  if (!slabs.multi_floor()) return 0;
  RandomStream rng(seed, EntityKind::kTestPoint, candidate, Purpose::kFloor);
  return static_cast<int>(rng.UniformInt(static_cast<uint64_t>(slabs.count)));
}

void AppendWalkFloors(const Scenario& scenario, const SlabModel& slabs, uint64_t seed,
                      int32_t walk, const WalkSamples& samples, FloorObservations* obs,
                      FloorTruth* truth) {
  RandomStream rng(seed, EntityKind::kWalk, static_cast<uint64_t>(walk), Purpose::kBarometer);
  std::vector<double> z = samples.true_z_m;
  z.resize(samples.time_ns.size(), scenario.client.height_m);
  const std::vector<double> pressure = SimulateBarometerPa(scenario.barometer, samples.time_ns, z, rng);
  for (size_t i = 0; i < pressure.size(); ++i) {
    obs->trajectory_baro_height_m.push_back(BaroHeightM(pressure[i], pressure.front()));
    truth->trajectory_z_m.push_back(z[i]);
    truth->trajectory_floor.push_back(slabs.PhoneFloor(z[i], scenario.client.height_m));
  }
}

double TestBaroHeightM(const Scenario& scenario, const SlabModel& slabs, uint64_t seed,
                       uint64_t candidate, int floor) {
  const BarometerConfig& b = scenario.barometer;
  RandomStream rng(seed, EntityKind::kTestPoint, candidate, Purpose::kBarometer);
  const double readings = std::max(1.0, std::floor(scenario.test_points.duration_s));
  const double var_pa2 = b.noise_pa * b.noise_pa * (1.0 + 1.0 / readings) +
                         b.drift_pa_per_sqrt_s * b.drift_pa_per_sqrt_s * b.reference_age_s;
  return slabs.FloorBaseZ(floor) + std::sqrt(var_pa2) / kPaPerM * rng.Normal();
}

}  // namespace peeploc::sim
