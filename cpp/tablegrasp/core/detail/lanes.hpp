#pragma once
// Four 32-bit lanes as one value (internal, not installed), for the per-pixel loops that the
// compiler does not vectorize by itself: GCC and clang vector extensions, an SSE2 register on
// x86-64, NEON on ARM. Casts between vector types of one size keep the bits; comparisons give
// all-ones lanes where true.
#include <cstdint>
#include <cstring>
#include <limits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace tablegrasp::detail {

using FloatLanes = float __attribute__((vector_size(16)));
using IntLanes = std::int32_t __attribute__((vector_size(16)));
using UintLanes = std::uint32_t __attribute__((vector_size(16)));
using Uint16Lanes = std::uint16_t __attribute__((vector_size(8)));
using ByteLanes = std::uint8_t __attribute__((vector_size(4)));
using DoubleLanes = double __attribute__((vector_size(16)));  // two 64-bit lanes

template <class Lanes, class T>
inline Lanes load_lanes(const T* p) {
  Lanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <class Lanes, class T>
inline void store_lanes(T* p, const Lanes& v) {
  std::memcpy(p, &v, sizeof v);
}

// `when_true` where the mask lane is all ones, `when_false` where it is zero.
inline FloatLanes select(IntLanes mask, FloatLanes when_true, FloatLanes when_false) {
  return FloatLanes((IntLanes(when_true) & mask) | (IntLanes(when_false) & ~mask));
}

// Four points given as x, y and z lanes, stored as twelve packed floats x0 y0 z0 x1 ... z3.
inline void store_interleaved(float* out, FloatLanes x, FloatLanes y, FloatLanes z) {
  const FloatLanes xy_low = __builtin_shufflevector(x, y, 0, 4, 1, 5);    // x0 y0 x1 y1
  const FloatLanes xy_high = __builtin_shufflevector(x, y, 2, 6, 3, 7);   // x2 y2 x3 y3
  const FloatLanes yz1 = __builtin_shufflevector(xy_low, z, 3, 5, 3, 5);  // y1 z1 . .
  store_lanes(out, FloatLanes(__builtin_shufflevector(xy_low, z, 0, 1, 4, 2)));
  store_lanes(out + 4, FloatLanes(__builtin_shufflevector(yz1, xy_high, 0, 1, 4, 5)));
  store_lanes(out + 8, FloatLanes(__builtin_shufflevector(z, xy_high, 2, 6, 7, 3)));
}

// The inverse: twelve packed floats x0 y0 z0 x1 ... z3 as x, y and z lanes.
inline void load_interleaved(const float* in, FloatLanes& x, FloatLanes& y, FloatLanes& z) {
  const FloatLanes a = load_lanes<FloatLanes>(in), b = load_lanes<FloatLanes>(in + 4),
                   c = load_lanes<FloatLanes>(in + 8);
  // Each shuffle takes its first two lanes from one operand, its last two from the other (one SSE
  // shufps): GCC 12 lowers other patterns through the stack, lane by lane.
  x = __builtin_shufflevector(a, __builtin_shufflevector(b, c, 2, 3, 5, 5), 0, 3, 4, 6);  // a0 a3 b2 c1
  y = __builtin_shufflevector(__builtin_shufflevector(a, b, 1, 1, 4, 4), __builtin_shufflevector(b, c, 3, 3, 6, 6), 0,
                              2, 4, 6);                                                   // a1 b0 b3 c2
  z = __builtin_shufflevector(__builtin_shufflevector(a, b, 2, 2, 5, 5), c, 0, 2, 4, 7);  // a2 b1 c0 c3
}

// Four bytes as lanes, and lanes (each 0-255) as four bytes. SSE2's packs and unpacks where there
// are some: the compilers' generic conversion goes through general registers lane by lane.
inline IntLanes load_bytes(const std::uint8_t* p) {
#if defined(__SSE2__)
  int word;
  std::memcpy(&word, p, sizeof word);
  const __m128i zero = _mm_setzero_si128();
  return IntLanes(_mm_unpacklo_epi16(_mm_unpacklo_epi8(_mm_cvtsi32_si128(word), zero), zero));
#else
  return __builtin_convertvector(load_lanes<ByteLanes>(p), IntLanes);
#endif
}
inline void store_bytes(std::uint8_t* p, IntLanes v) {
#if defined(__SSE2__)
  const __m128i words = _mm_packs_epi32(__m128i(v), __m128i(v));
  const int word = _mm_cvtsi128_si32(_mm_packus_epi16(words, words));
  std::memcpy(p, &word, sizeof word);
#else
  store_lanes(p, __builtin_convertvector(v, ByteLanes));
#endif
}

// The smaller and the larger of each lane pair (SSE's minps and maxps: b's lane where a's is NaN).
inline FloatLanes minimum(FloatLanes a, FloatLanes b) {
#if defined(__SSE2__)
  return FloatLanes(_mm_min_ps(__m128(a), __m128(b)));
#else
  return select(a < b, a, b);
#endif
}
inline FloatLanes maximum(FloatLanes a, FloatLanes b) {
#if defined(__SSE2__)
  return FloatLanes(_mm_max_ps(__m128(a), __m128(b)));
#else
  return select(a > b, a, b);
#endif
}

// v clamped to [low, high], lane by lane (v not NaN).
inline FloatLanes clamp(FloatLanes v, FloatLanes low, FloatLanes high) { return minimum(maximum(v, low), high); }

// Each lane (|v| <= 2^22) rounded to the nearest integer, ties to even, as x + 1.5 * 2^23 - 1.5 * 2^23
// rounds it: SSE2's cvtps2dq in one instruction (both follow the rounding mode, by default that).
inline IntLanes round_to_int(FloatLanes v) {
#if defined(__SSE2__)
  return IntLanes(_mm_cvtps_epi32(__m128(v)));
#else
  constexpr float kShift = 12582912.0f;  // 1.5 * 2^23: from 2^23 up floats are integers
  return __builtin_convertvector((v + kShift) - kShift, IntLanes);
#endif
}

// -v where the mask lane is all ones, v where it is zero: the sign bit flipped, as negation does.
inline FloatLanes negate_where(IntLanes mask, FloatLanes v) {
  return FloatLanes(IntLanes(v) ^ (mask & std::numeric_limits<std::int32_t>::min()));
}

// v where the mask lane is all ones, +0 where it is zero.
inline FloatLanes masked(IntLanes mask, FloatLanes v) { return FloatLanes(IntLanes(v) & mask); }

// |v|, lane by lane (the sign bit cleared; NaN stays NaN).
inline FloatLanes absolute(FloatLanes v) { return FloatLanes(IntLanes(v) & 0x7fffffff); }

// The square root of each lane, correctly rounded as the scalar one.
inline FloatLanes square_root(FloatLanes v) {
#if defined(__SSE2__)
  return FloatLanes(_mm_sqrt_ps(__m128(v)));
#else
  return FloatLanes{__builtin_sqrtf(v[0]), __builtin_sqrtf(v[1]), __builtin_sqrtf(v[2]), __builtin_sqrtf(v[3])};
#endif
}

// Four rows of four lanes transposed in place: lane k of row j becomes lane j of row k.
inline void transpose(FloatLanes& a, FloatLanes& b, FloatLanes& c, FloatLanes& d) {
  const FloatLanes ab_low = __builtin_shufflevector(a, b, 0, 4, 1, 5),
                   ab_high = __builtin_shufflevector(a, b, 2, 6, 3, 7);
  const FloatLanes cd_low = __builtin_shufflevector(c, d, 0, 4, 1, 5),
                   cd_high = __builtin_shufflevector(c, d, 2, 6, 3, 7);
  a = __builtin_shufflevector(ab_low, cd_low, 0, 1, 4, 5);
  b = __builtin_shufflevector(ab_low, cd_low, 2, 3, 6, 7);
  c = __builtin_shufflevector(ab_high, cd_high, 0, 1, 4, 5);
  d = __builtin_shufflevector(ab_high, cd_high, 2, 3, 6, 7);
}

// Bit k set where lane k is all ones (a comparison's true).
inline int lane_bits(IntLanes v) {
#if defined(__SSE2__)
  return _mm_movemask_ps(__m128(v));
#else
  return (v[0] & 1) | (v[1] & 2) | (v[2] & 4) | (v[3] & 8);
#endif
}

// How many bits of lane_bits are set, by a table (summing the lanes moves each one to a general
// register).
inline constexpr std::uint8_t kBitsSet[16] = {0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4};

// How many lanes of a comparison's mask are true.
inline int count_true(IntLanes mask) { return kBitsSet[lane_bits(mask)]; }

// The indices first + k of the lanes k set in `bits` (lane_bits), stored packed from out[0] on;
// returns how many. Four ints are always written (past the kept ones, any value), so out needs
// room for four. One table add and one store: no chain of dependent stores and counts per lane.
inline int store_kept_indices(std::int32_t* out, std::int32_t first, int bits) {
  static constexpr IntLanes kKeptLanes[16] = {
      {0, 0, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 0}, {0, 1, 0, 0}, {2, 0, 0, 0}, {0, 2, 0, 0}, {1, 2, 0, 0}, {0, 1, 2, 0},
      {3, 0, 0, 0}, {0, 3, 0, 0}, {1, 3, 0, 0}, {0, 1, 3, 0}, {2, 3, 0, 0}, {0, 2, 3, 0}, {1, 2, 3, 0}, {0, 1, 2, 3}};
  store_lanes(out, kKeptLanes[bits] + first);
  return kBitsSet[bits];
}

}  // namespace tablegrasp::detail
