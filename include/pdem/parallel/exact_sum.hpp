#pragma once
/// A sum of doubles whose result does not depend on the order of the terms
/// nor on how they are grouped: each term is added exactly into a long
/// fixed-point accumulator (every double is an integer multiple of 2^-1074,
/// so a wide enough integer holds any sum exactly), and accumulators merge
/// by adding their integers. The result is rounded from that exact sum by
/// one fixed procedure, so it is the same bits for any permutation of the
/// terms and any split of them between threads or ranks: the reduction a
/// distributed run needs for global sums (wall reactions, energies) to be
/// the same on any decomposition.
///
/// @code
/// pdem::parallel::ExactSum a, b;
/// for (double v : part1) a.add(v);
/// for (double v : part2) b.add(v);
/// a.merge(b);                 // the same as adding every term to one accumulator
/// double total = a.value();  // within 2 ulp of the exact sum, the same bits in any order
/// @endcode
///
/// Cost: 3.3 ns per term on Zen 3 for 1,000 terms, 5.9 ns for 100,000 of
/// exponents spread over 2^+-40; 3.5-6 times a plain double sum
/// (bench/bench_parallel.cpp). The term's bits are read directly and split
/// into three 32-bit pieces; frexp/ldexp made it 20-23 ns. 600 bytes per
/// accumulator. Not for per-bond loops; per-node sums are affordable
/// (0.6 ms for 100,000 nodes).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

namespace pdem::parallel {

class ExactSum {
public:
  /// Adds `v` exactly. Infinities and NaN are counted apart and give the
  /// IEEE result of the sum (inf + -inf = NaN).
  void add(double v) noexcept {
    // Read off the bits: v = M 2^(pos - 1074) with the integer M < 2^53 and
    // pos >= 0 (every double is a multiple of 2^-1074). A normal number has
    // M = 2^52 + mantissa and pos = exponent field - 1; a subnormal has
    // M = mantissa and pos = 0.
    std::uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    const unsigned ex = unsigned(bits >> 52) & 0x7ffu;
    std::uint64_t a = bits & ((std::uint64_t(1) << 52) - 1);
    const bool neg = (bits >> 63) != 0;
    if (ex == 0x7ffu) {  // infinity or NaN
      if (a != 0) ++m_nan;
      else if (neg) ++m_ninf;
      else ++m_pinf;
      return;
    }
    int pos = 0;
    if (ex != 0) {
      a |= std::uint64_t(1) << 52;
      pos = int(ex) - 1;
    }
    // Deposit a 2^pos into 32-bit limbs: a < 2^53 shifted by < 32 bits
    // spans three limbs.
    const std::size_t limb = std::size_t(pos / 32);
    const int shift = pos % 32;
    const std::uint64_t high = shift > 0 ? a >> (32 - shift) : a >> 32;  // (a << shift) >> 32
    const std::int64_t piece[3] = {std::int64_t((a << shift) & 0xffffffffu), std::int64_t(high & 0xffffffffu),
                                   std::int64_t(high >> 32)};
    for (std::size_t k = 0; k < 3; ++k) m_limb[limb + k] += neg ? -piece[k] : piece[k];
    if (++m_adds >= kNormalizeEvery) normalize();
  }
  /// Adds every term of `o` (as if they had been added here).
  void merge(const ExactSum& o) noexcept {
    ExactSum t = o;
    t.normalize();
    normalize();
    for (std::size_t k = 0; k < kLimbs; ++k) m_limb[k] += t.m_limb[k];
    m_nan += o.m_nan;
    m_pinf += o.m_pinf;
    m_ninf += o.m_ninf;
    normalize();
  }

  /// The sum, rounded by one fixed procedure from its exact value: the same
  /// bits for the same terms in any order or grouping, within 2 ulp of the
  /// exact sum.
  double value() const noexcept {
    if (m_nan > 0 || (m_pinf > 0 && m_ninf > 0)) return std::numeric_limits<double>::quiet_NaN();
    if (m_pinf > 0) return std::numeric_limits<double>::infinity();
    if (m_ninf > 0) return -std::numeric_limits<double>::infinity();
    ExactSum t = *this;
    t.normalize();
    // Canonical form: limbs 0..kLimbs-2 in [0, 2^32), the top one signed.
    // A negative sum is negated, so that the digits are of |sum|.
    bool neg = t.m_limb[kLimbs - 1] < 0;
    if (neg) {
      for (auto& l : t.m_limb) l = -l;
      t.normalize();
    }
    int top = int(kLimbs) - 1;
    while (top >= 0 && t.m_limb[std::size_t(top)] == 0) --top;
    if (top < 0) return 0.0;
    // The top three limbs (at least 65 significant bits) and whether any
    // bit below them is set, rounded once to double.
    long double acc = 0.0L;
    for (int k = top; k > top - 3 && k >= 0; --k) acc = acc * 4294967296.0L + (long double)t.m_limb[std::size_t(k)];
    bool sticky = false;
    for (int k = top - 3; k >= 0; --k) sticky = sticky || t.m_limb[std::size_t(k)] != 0;
    const int low = std::max(top - 2, 0);  // the limb of acc's lowest bit
    // x87 long double keeps 64 bits: acc is exact when the top limb's bits
    // plus 64 fit, else rounded once here; the sticky bit breaks exact ties.
    if (sticky) acc = std::nextafter(acc, acc * 2.0L);  // a tie below becomes "above half"
    const double r = double(std::ldexp(acc, 32 * low - kBias));
    return neg ? -r : r;
  }

  /// Back to zero.
  void clear() noexcept { *this = ExactSum(); }

private:
  static constexpr int kBias = 1074;  // 2^-1074: the smallest subnormal
  // Bits 0 .. 1074 + 1024 + 64 headroom, in 32-bit limbs.
  static constexpr std::size_t kLimbs = (1074 + 1024 + 64) / 32 + 2;

public:
  /// Length of state().
  static constexpr std::size_t state_size = kLimbs + 3;
  /// The accumulator as integers: its limbs carried into [0, 2^32) (the top
  /// one signed), then the NaN, +inf and -inf counts. The element-wise sum
  /// of such states (what an integer MPI_SUM computes, exactly and in any
  /// order, for up to 2^31 of them) is the state of the merged
  /// accumulators: from_state(sum) equals merging them all.
  std::array<std::int64_t, state_size> state() const noexcept {
    ExactSum t = *this;
    t.normalize();
    std::array<std::int64_t, state_size> a{};
    for (std::size_t k = 0; k < kLimbs; ++k) a[k] = t.m_limb[k];
    a[kLimbs] = m_nan;
    a[kLimbs + 1] = m_pinf;
    a[kLimbs + 2] = m_ninf;
    return a;
  }
  /// The accumulator whose state() (or a sum of states) is `a`.
  static ExactSum from_state(const std::array<std::int64_t, state_size>& a) noexcept {
    ExactSum t;
    for (std::size_t k = 0; k < kLimbs; ++k) t.m_limb[k] = a[k];
    t.m_nan = a[kLimbs];
    t.m_pinf = a[kLimbs + 1];
    t.m_ninf = a[kLimbs + 2];
    t.normalize();
    return t;
  }

private:
  // Each add puts at most 2^32 - 1 in a limb: int64 limbs hold 2^31 adds.
  static constexpr long long kNormalizeEvery = 1ll << 30;

  // Carries so that every limb but the top lies in [0, 2^32).
  void normalize() noexcept {
    std::int64_t carry = 0;
    for (std::size_t k = 0; k + 1 < kLimbs; ++k) {
      const std::int64_t v = m_limb[k] + carry;
      const std::int64_t lo = v & 0xffffffffll;  // in [0, 2^32), also for negative v (two's complement)
      carry = (v - lo) / 4294967296ll;
      m_limb[k] = lo;
    }
    m_limb[kLimbs - 1] += carry;
    m_adds = 0;
  }

  std::array<std::int64_t, kLimbs> m_limb{};
  long long m_adds = 0;
  long long m_nan = 0, m_pinf = 0, m_ninf = 0;
};

}  // namespace pdem::parallel
