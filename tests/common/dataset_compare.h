// Exact comparisons of two datasets, column by column, split where tests need
// a part: a crowd row budget changes only the crowd rows, an ingest only what
// the recording carries. Shared by the io, simulator and firmware tests.
#pragma once

#include <tuple>

#include <gtest/gtest.h>

#include "peeploc/core/dataset.h"

namespace peeploc::testing {

// A member of a table or record and its name, for the failure message.
template <typename Table, typename Value>
struct Column {
  const char* name;
  Value Table::*member;
};
// Explicit guide: GCC 12 deduces aggregates (C++20 P1816) without it, clang 14
// (the tsan and fuzz presets) does not.
template <typename Table, typename Value>
Column(const char*, Value Table::*) -> Column<Table, Value>;

// EXPECT_EQ on one member of two tables (or records); a failure names the
// table and the member.
template <typename Table, typename Value>
void ExpectSameColumn(const char* table, const Table& x, const Table& y, const Column<Table, Value>& column) {
  EXPECT_EQ(x.*column.member, y.*column.member) << table << "." << column.name;
}

// ExpectSameColumn on each listed member.
template <typename Table, typename... Values>
void ExpectSameColumns(const char* table, const Table& x, const Table& y, Column<Table, Values>... columns) {
  (ExpectSameColumn(table, x, y, columns), ...);
}

// Row i of x against row j of y in each listed column; the failure names the
// first column that differs and its two values.
template <typename Table, typename... Values>
::testing::AssertionResult SameRow(const Table& x, size_t i, const Table& y, size_t j,
                                   const std::tuple<Column<Table, Values>...>& columns) {
  ::testing::AssertionResult result = ::testing::AssertionSuccess();
  std::apply(
      [&](const auto&... column) {
        (void)(((x.*column.member)[i] == (y.*column.member)[j] ||
                (result = ::testing::AssertionFailure() << column.name << ": " << (x.*column.member)[i]
                                                        << " != " << (y.*column.member)[j],
                 false)) &&
               ...);
      },
      columns);
  return result;
}

// The reading tables' columns but rssi_dbm (which the firmware's record
// rounds to whole dBm).
inline constexpr auto kCrowdColumnsButRssi =
    std::tuple{Column{"time_ns", &CrowdTable::time_ns}, Column{"walk", &CrowdTable::walk},
               Column{"est_x_m", &CrowdTable::est_x_m}, Column{"est_y_m", &CrowdTable::est_y_m},
               Column{"ap", &CrowdTable::ap}, Column{"rtt_cycles", &CrowdTable::rtt_cycles},
               Column{"rtt_ns", &CrowdTable::rtt_ns}};
inline constexpr auto kTestColumnsButRssi =
    std::tuple{Column{"point", &TestReadingTable::point}, Column{"time_ns", &TestReadingTable::time_ns},
               Column{"ap", &TestReadingTable::ap}, Column{"rtt_cycles", &TestReadingTable::rtt_cycles},
               Column{"rtt_ns", &TestReadingTable::rtt_ns}};

inline void ExpectSameCrowdRows(const Observations& x, const Observations& y) {
  std::apply(
      [&](auto... column) {
        ExpectSameColumns("crowd", x.crowd, y.crowd, column..., Column{"rssi_dbm", &CrowdTable::rssi_dbm});
      },
      kCrowdColumnsButRssi);
}

inline void ExpectSameTestRows(const Observations& x, const Observations& y) {
  std::apply(
      [&](auto... column) {
        ExpectSameColumns("test", x.test, y.test, column..., Column{"rssi_dbm", &TestReadingTable::rssi_dbm});
      },
      kTestColumnsButRssi);
}

// The APs, devices, walks, trajectories, test points and test rows.
inline void ExpectSameNonCrowdRows(const Observations& x, const Observations& y) {
  EXPECT_EQ(x.aps.bssid, y.aps.bssid);
  EXPECT_EQ(x.device_names, y.device_names);
  ExpectSameColumns("walks", x.walks, y.walks, Column{"device", &WalkTable::device},
                    Column{"start_ns", &WalkTable::start_ns}, Column{"switch_ns", &WalkTable::switch_ns},
                    Column{"end_ns", &WalkTable::end_ns});
  using T = TrajectoryTable;
  ExpectSameColumns("trajectory", x.trajectory, y.trajectory, Column{"walk", &T::walk},
                    Column{"time_ns", &T::time_ns}, Column{"est_x_m", &T::est_x_m},
                    Column{"est_y_m", &T::est_y_m}, Column{"source", &T::source});
  ExpectSameColumns("test_points", x.test_points, y.test_points, Column{"device", &TestPointTable::device},
                    Column{"discarded", &TestPointTable::discarded});
  ExpectSameTestRows(x, y);
}

inline void ExpectSameCrowdTruth(const Truth& s, const Truth& t) {
  ExpectSameColumns("truth", s, t, Column{"crowd_x_m", &Truth::crowd_x_m}, Column{"crowd_y_m", &Truth::crowd_y_m},
                    Column{"crowd_walls", &Truth::crowd_walls}, Column{"crowd_los", &Truth::crowd_los});
}

// The APs' and devices' truth and the trajectories' and test points'.
inline void ExpectSameNonCrowdTruth(const Truth& s, const Truth& t) {
  using A = ApTruthTable;
  ExpectSameColumns("truth.aps", s.aps, t.aps, Column{"x_m", &A::x_m}, Column{"y_m", &A::y_m},
                    Column{"z_m", &A::z_m}, Column{"processing_ns", &A::processing_ns}, Column{"model", &A::model},
                    Column{"tx_power_dbm", &A::tx_power_dbm});
  using T = Truth;
  ExpectSameColumns("truth", s, t, Column{"ap_model_names", &T::ap_model_names},
                    Column{"device_offset_ns", &T::device_offset_ns}, Column{"trajectory_x_m", &T::trajectory_x_m},
                    Column{"trajectory_y_m", &T::trajectory_y_m}, Column{"test_x_m", &T::test_x_m},
                    Column{"test_y_m", &T::test_y_m}, Column{"test_walls", &T::test_walls},
                    Column{"test_los", &T::test_los});
}

// Every field: meta, world, every table, and the truth (present in both or
// in neither).
inline void ExpectSameDataset(const Dataset& a, const Dataset& b) {
  const Observations& x = a.obs;
  const Observations& y = b.obs;
  ExpectSameColumns("meta", x.meta, y.meta, Column{"scenario_name", &Meta::scenario_name},
                    Column{"scenario_text", &Meta::scenario_text}, Column{"seed", &Meta::seed},
                    Column{"software_version", &Meta::software_version}, Column{"source", &Meta::source});
  EXPECT_EQ(x.world.bounds.min, y.world.bounds.min);
  EXPECT_EQ(x.world.bounds.max, y.world.bounds.max);
  ASSERT_EQ(x.world.walls.size(), y.world.walls.size());
  for (size_t i = 0; i < x.world.walls.size(); ++i) {
    EXPECT_EQ(x.world.walls[i].segment.a, y.world.walls[i].segment.a) << "wall " << i;
    EXPECT_EQ(x.world.walls[i].segment.b, y.world.walls[i].segment.b) << "wall " << i;
    EXPECT_EQ(x.world.walls[i].material, y.world.walls[i].material) << "wall " << i;
    EXPECT_EQ(x.world.walls[i].exterior, y.world.walls[i].exterior) << "wall " << i;
  }
  ASSERT_EQ(x.world.materials.size(), y.world.materials.size());
  for (size_t i = 0; i < x.world.materials.size(); ++i) {
    EXPECT_EQ(x.world.materials[i].name, y.world.materials[i].name);
    EXPECT_EQ(x.world.materials[i].attenuation_db, y.world.materials[i].attenuation_db);
    EXPECT_EQ(x.world.materials[i].excess_delay_ns, y.world.materials[i].excess_delay_ns);
    EXPECT_EQ(x.world.materials[i].multipath_excess, y.world.materials[i].multipath_excess);
  }
  EXPECT_EQ(x.world.entrances, y.world.entrances);
  ExpectSameCrowdRows(x, y);
  ExpectSameNonCrowdRows(x, y);
  ASSERT_EQ(a.truth.has_value(), b.truth.has_value());
  if (!a.truth.has_value()) return;
  ExpectSameCrowdTruth(*a.truth, *b.truth);
  ExpectSameNonCrowdTruth(*a.truth, *b.truth);
}

}  // namespace peeploc::testing
