// The AVX-512 transport kernels against the portable ones: the same map bit
// for bit, on grids with partial vectors, edge rows and planes, for flows
// that go one way, the other way and both ways along a row.
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "auvmap/common/channel_flow.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/common/field_map.hpp"
#include "auvmap/common/flow_field.hpp"

namespace auvmap {
namespace {

// Turns along every axis: u, v and w change sign inside the grid, so rows
// of faces flow one way, the other way, or both.
class TurningFlow final : public FlowField {
 public:
  Vector3 Velocity(const Vector3& p, double) const override {
    return Vector3(0.4 * std::sin(0.31 * p[1] + 0.2 * p[2]), -0.35 * std::cos(0.27 * p[0]),
                   0.3 * std::sin(0.5 * p[0] - 0.4 * p[1]));
  }
  std::string Describe() const override { return "turning test flow"; }
};

struct Case {
  const char* name;
  int nx, ny, nz;
  // 0 uniform +, 1 uniform -, 2 turning, 3 channel, 4 horizontal turning,
  // 5 solid-body rotation (horizontal, the same on every layer)
  int flow;
  double diffusivity, process_noise;
};

FieldMap::State Predicted(const Case& c, const TransportTuning& tuning) {
  const Grid3 g({c.nx, c.ny, c.nz}, Vector3(1, 1, 0.5), Vector3::Zero());
  const UniformFlow forward(Vector3(0.2, 0.15, 0.08)), backward(Vector3(-0.25, -0.1, -0.07));
  const TurningFlow turning;
  ChannelFlowConfig channel_config;
  channel_config.mean_speed_m_s = 0.3;
  channel_config.box_size_m = Vector3(c.nx, c.ny, 0.5 * c.nz);
  const ChannelFlow channel(channel_config);
  const SolidBodyRotation rotation(0.5 * c.nx, 0.4 * c.ny, 0.3 / c.nx);
  const FlowField* flows[] = {&forward, &backward, &turning, &channel, &turning, &rotation};
  FaceVelocities faces = flows[c.flow]->OnFaces(g, 0.0);
  if (c.flow == 4) std::fill(faces.uz.begin(), faces.uz.end(), 0.0);
  FieldMapConfig cfg;
  cfg.prior_mean = 0.0;  // y = 0 in unknown water: zeros of either sign would show
  cfg.prior_variance = 4.0;
  cfg.diffusivity_m2_s = c.diffusivity;
  cfg.process_noise = c.process_noise;
  cfg.transport = tuning;
  FieldMap map(g, cfg);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> value(-2.0, 3.0), variance(0.01, 3.0);
  for (std::size_t n = 0; n < g.size(); ++n) {
    // A block of cells holds estimates near the smallest the transport
    // keeps (about 1e-289), which both kernel sets must set to zero alike.
    const int i = g.Unlinear(n).i;
    const double scale = 4 * i >= c.nx && 2 * i < c.nx ? 0x1p-958 : 1.0;
    if (rng() % 3 != 0) map.SetCell(n, value(rng) * scale, variance(rng));
  }
  EXPECT_EQ(map.kernels(), tuning.kernels);
  const FlowStep step(faces, 1.5, cfg);
  for (int s = 0; s < 4; ++s) map.Predict(step);
  return map.SaveState();
}

std::size_t DifferingCells(const FieldMap::State& a, const FieldMap::State& b) {
  std::size_t differ = 0;
  for (std::size_t n = 0; n < a.info.size(); ++n)
    if (std::memcmp(&a.info[n], &b.info[n], sizeof(double)) != 0 || std::memcmp(&a.y[n], &b.y[n], sizeof(double)) != 0)
      ++differ;
  return differ;
}

TEST(TransportKernels, WideKernelsGiveThePortableMapBitForBit) {
  if (!WideTransportKernelsAvailable()) GTEST_SKIP() << "this CPU has no AVX-512";
  const Case cases[] = {
      {"3D current, partial vectors", 37, 11, 9, 0, 0.0, 0.0},
      {"3D current against the axes", 37, 11, 9, 1, 0.0, 1e-3},
      {"turning flow", 45, 13, 8, 2, 0.0, 1e-3},
      {"turning flow with diffusion", 45, 13, 8, 2, 0.02, 1e-3},
      {"channel", 100, 9, 7, 3, 0.0, 1e-4},
      {"horizontal turning flow", 29, 12, 3, 4, 0.0, 1e-3},
      {"solid-body rotation", 43, 17, 3, 5, 0.0, 1e-3},
      {"rows of 8", 8, 6, 6, 2, 0.0, 0.0},
      {"rows shorter than a vector", 5, 7, 6, 2, 0.01, 0.0},
      {"rows of 4, one way", 4, 6, 5, 0, 0.0, 1e-3},
      {"too small for interior rows", 3, 3, 3, 2, 0.0, 1e-3},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const FieldMap::State portable = Predicted(c, TransportTuning{TransportKernels::kPortable});
    const FieldMap::State wide = Predicted(c, TransportTuning{TransportKernels::kWide});
    ASSERT_EQ(portable.info.size(), wide.info.size());
    EXPECT_EQ(DifferingCells(portable, wide), 0u);
  }
}

// The vertical transport goes through the grid in slabs of rows; a slab's
// first faces read rows the slab before has already updated (which must
// still hold their old values then). Any slab height gives one slab's map.
TEST(TransportKernels, AnySlabHeightGivesTheSameMapBitForBit) {
  const Case cases[] = {
      {"turning flow", 45, 13, 8, 2, 0.0, 1e-3},
      {"turning flow with diffusion", 21, 13, 8, 2, 0.02, 1e-3},
      {"channel", 40, 11, 7, 3, 0.0, 1e-4},
      {"horizontal flow with vertical diffusion", 29, 12, 5, 4, 0.03, 0.0},
  };
  for (TransportKernels kernels : {TransportKernels::kPortable, TransportKernels::kWide}) {
    if (kernels == TransportKernels::kWide && !WideTransportKernelsAvailable()) continue;
    for (const Case& c : cases) {
      SCOPED_TRACE(c.name);
      const FieldMap::State one_slab = Predicted(c, TransportTuning{kernels, c.ny});
      for (int rows : {2, 3, 4, 6, 0}) {
        SCOPED_TRACE("slabs of " + std::to_string(rows) + " rows");
        EXPECT_EQ(DifferingCells(one_slab, Predicted(c, TransportTuning{kernels, rows})), 0u);
      }
      // Sized from a cache so small that every slab has the fewest rows.
      EXPECT_EQ(DifferingCells(one_slab, Predicted(c, TransportTuning{kernels, 0, 4096})), 0u);
    }
  }
}

// Each map has its own tuning: two maps in one process run different
// kernels side by side.
TEST(TransportKernels, EachMapRunsTheKernelsItsConfigNames) {
  const Grid3 g({8, 4, 2}, Vector3(1, 1, 1), Vector3::Zero());
  FieldMapConfig portable, wide;
  portable.transport.kernels = TransportKernels::kPortable;
  wide.transport.kernels = TransportKernels::kWide;
  EXPECT_EQ(FieldMap(g, portable).kernels(), TransportKernels::kPortable);
  EXPECT_EQ(FieldMap(g, wide).kernels(),
            WideTransportKernelsAvailable() ? TransportKernels::kWide : TransportKernels::kPortable);
}

TEST(TransportKernels, ATuningOutsideItsRangeIsRefused) {
  const Grid3 g({8, 4, 2}, Vector3(1, 1, 1), Vector3::Zero());
  FieldMapConfig c;
  c.transport.slab_rows = -1;
  try {
    FieldMap map(g, c);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "map.transport.slab_rows = -1: must be >= 0");
  }
  c.transport = TransportTuning{};
  c.transport.l2_cache_bytes = 0;
  try {
    FieldMap map(g, c);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "map.transport.l2_cache_bytes = 0: must be > 0");
  }
}

}  // namespace
}  // namespace auvmap
