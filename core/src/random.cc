#include "peeploc/core/random.h"

#include <bit>
#include <cmath>

#include "ziggurat_tables.h"

namespace peeploc {

uint64_t SplitMix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

namespace {
// The ziggurat's decoding of one 64-bit draw (RandomStream::Normal).
struct ZigDraw {
  unsigned layer;  // bits 0-7
  uint64_t sign;   // bit 8, moved to the double's sign bit
  uint64_t j;      // bits 11-63: the position in the layer's box, in units of x[layer] / 2^53
  double x;        // j x[layer] / 2^53
};

inline ZigDraw DecodeZig(uint64_t bits) {
  const auto layer = static_cast<unsigned>(bits & 0xFFu);
  const uint64_t j = bits >> 11;
  return {layer, (bits & 0x100u) << 55, j, static_cast<double>(j) * ziggurat::kZigW[layer]};
}

// The sign is applied to the bits, not through a 50 % unpredictable branch.
inline double WithSign(double x, uint64_t sign) {
  return std::bit_cast<double>(std::bit_cast<uint64_t>(x) ^ sign);
}

// Mixes the parts of a stream key into one 64-bit value; each part goes through
// the SplitMix64 finaliser so that nearby keys give unrelated streams.
uint64_t MixKey(uint64_t seed, uint64_t kind, uint64_t id, uint64_t purpose) {
  uint64_t state = seed;
  uint64_t h = SplitMix64(state);
  state = h ^ (kind * 0xD6E8FEB86659FD93ull);
  h = SplitMix64(state);
  state = h ^ (id * 0xA0761D6478BD642Full);
  h = SplitMix64(state);
  state = h ^ (purpose * 0xE7037ED1A0B428DBull);
  return SplitMix64(state);
}
}  // namespace

RandomStream::RandomStream(uint64_t raw_seed) {
  uint64_t state = raw_seed;
  for (auto& word : s_) word = SplitMix64(state);
}

RandomStream::RandomStream(uint64_t seed, EntityKind kind, uint64_t entity_id, Purpose purpose)
    : RandomStream(MixKey(seed, static_cast<uint64_t>(kind), entity_id,
                          static_cast<uint64_t>(purpose))) {}

uint64_t RandomStream::UniformInt(uint64_t n) {
  // Lemire's nearly-divisionless method with rejection: unbiased.
  uint64_t x = NextU64();
  __uint128_t m = static_cast<__uint128_t>(x) * n;
  auto low = static_cast<uint64_t>(m);
  if (low < n) {
    const uint64_t threshold = (0 - n) % n;
    while (low < threshold) {
      x = NextU64();
      m = static_cast<__uint128_t>(x) * n;
      low = static_cast<uint64_t>(m);
    }
  }
  return static_cast<uint64_t>(m >> 64);
}

// Marsaglia's exact tail beyond r: for x = E1 / r, y = E2 (E1, E2 standard
// exponential), accepting 2y > x^2 leaves r + x with density proportional to
// exp(-r x - x^2 / 2), i.e. to exp(-(r + x)^2 / 2) on x >= 0 (Marsaglia and
// Tsang 2000, Section 4). 1 - U is in (0, 1], so the logs are finite.
double RandomStream::NormalTail() {
  double x = 0.0, y = 0.0;
  do {
    x = -std::log(1.0 - Uniform()) / ziggurat::kZigR;
    y = -std::log(1.0 - Uniform());
  } while (y + y < x * x);
  return ziggurat::kZigR + x;
}

// 256-layer ziggurat (Marsaglia and Tsang 2000; layer and value from disjoint
// bits of one 64-bit draw, as Doornik 2005 recommends, so they are independent):
// bits 0-7 pick the layer, bit 8 the sign and bits 11-63 a 53-bit j, the
// position x = j x[layer] / 2^53 in the layer's box. Tables and their
// derivation: scripts/gen_ziggurat_tables.py. 98.5 % of draws end at the
// first test (one generator step, a multiply, a compare), inlined here; the
// rest go to NormalSlow(): the wedge test against exp(-x^2/2) (an extra
// uniform) or the tail (layer 0), and a fresh draw after a wedge rejection.
//
// Platform independence: the accepted value is the single correctly rounded
// product j * kZigW[layer] (or r + a tail value, the only libm-dependent bits,
// one draw in 3,900: the tail's log), and exp() is used only in a
// comparison, where a last-bit difference between libms could flip a decision
// only when y lies within an ulp of the curve. No expression on the value's
// path is a multiply-add, so -ffp-contract cannot change it.
//
// The fast path is RandomStream::Normal() in random.h (inline): the same
// decoding as DecodeZig, the same product, the same test, from kNormalTables,
// a copy of the generated tables.
namespace internal {
namespace {
constexpr NormalTables MakeNormalTables() {
  NormalTables t{};
  for (int i = 0; i < ziggurat::kZigLayers; ++i) {
    t.k[i] = ziggurat::kZigK[i];
    t.w[i] = ziggurat::kZigW[i];
  }
  return t;
}
}  // namespace
constinit const NormalTables kNormalTables = MakeNormalTables();
}  // namespace internal
static_assert(ziggurat::kZigLayers == 256);

// Out of line, so that Normal() stays a short leaf function.
[[gnu::noinline]] double RandomStream::NormalSlow(unsigned layer, double x, uint64_t sign) {
  using ziggurat::kZigF;
  for (;;) {
    if (layer == 0) return WithSign(NormalTail(), sign);
    // Wedge: (x, y) uniform in the layer's box [0, x[i]] x [f(x[i]), f(x[i+1])];
    // keep x when the point lies under f, else start over with fresh bits.
    const double y = kZigF[layer] + Uniform() * (kZigF[layer + 1] - kZigF[layer]);
    if (y < std::exp(-0.5 * x * x)) return WithSign(x, sign);
    const ZigDraw d = DecodeZig(NextU64());
    if (d.j < ziggurat::kZigK[d.layer]) return WithSign(d.x, d.sign);
    layer = d.layer;
    x = d.x;
    sign = d.sign;
  }
}

double RandomStream::Exponential(double mean) {
  // 1 - U is in (0, 1], so the log is finite.
  return -mean * std::log(1.0 - Uniform());
}

}  // namespace peeploc
