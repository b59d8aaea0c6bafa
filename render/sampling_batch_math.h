// SPDX-License-Identifier: AGPL-3.0-or-later
// The `samples` batches' arithmetic written once for every instruction set: expDecay's
// opacity and expm1OverR (render/special_functions.h), term for term, on the vector
// primitives `O` of the including unit (render/sampling_batch_avx512.cpp,
// render/sampling_batch_avx2.cpp). Internal linkage (an anonymous namespace), so that each
// unit keeps its own copy compiled for its instruction set (see render/exact_kernel.h).
//
// What `O` provides: V (doubles in lanes); splat, add, sub, mul, negate, pick(less(a, b), ...)
// and less on V; aboveHalfLn2(τ, x) (x where τ > ln 2 / 2 or τ is NaN, else 0, as
// expDecay's range reduction has it) and powerOfTwo(n) (2^n for a whole n in −1022 … 0).
#pragma once

namespace tet::sampling_batch {
namespace {

// expm1(r)/r, Estrin's scheme term for term as expm1OverR().
template <class O>
inline typename O::V expm1OverR(typename O::V r) {
  double c[13];
  double factorial = 1.0;
  for (int k = 0; k < 13; ++k) c[k] = 1.0 / (factorial *= k + 1);
  auto k = [&](int i) { return O::splat(c[i]); };
  const auto r2 = O::mul(r, r), r4 = O::mul(r2, r2), r8 = O::mul(r4, r4);
  auto pair = [&](int i) { return O::add(k(i), O::mul(k(i + 1), r)); };
  const auto a0 = pair(0), a1 = pair(2), a2 = pair(4), a3 = pair(6), a4 = pair(8), a5 = pair(10);
  const auto b0 = O::add(a0, O::mul(a1, r2)), b1 = O::add(a2, O::mul(a3, r2));
  const auto b2 = O::add(a4, O::mul(a5, r2));
  return O::add(O::add(b0, O::mul(b1, r4)), O::mul(O::add(b2, O::mul(k(12), r4)), r8));
}

// expDecay(τ).opacity, as there.
template <class O>
inline typename O::V opacityOf(typename O::V tau) {
  const auto kInvLn2 = O::splat(1.4426950408889634);
  const auto kLn2Hi = O::splat(6.93147180369123816490e-01);
  const auto kLn2Lo = O::splat(1.90821492927058770002e-10);
  const auto kShift = O::splat(6755399441055744.0);
  const auto cap = O::splat(708.0);
  const auto capped = O::pick(O::less(cap, tau), tau, cap);  // std::min(τ, 708)
  const auto x = O::negate(capped);
  const auto rounded = O::sub(O::add(O::mul(x, kInvLn2), kShift), kShift);
  const auto n = O::aboveHalfLn2(tau, rounded);
  const auto r = O::sub(O::sub(x, O::mul(n, kLn2Hi)), O::mul(n, kLn2Lo));
  const auto scale = O::powerOfTwo(n);
  const auto scaledP = O::mul(O::mul(scale, r), expm1OverR<O>(r));
  return O::sub(O::sub(O::splat(1.0), scale), scaledP);
}

}  // namespace
}  // namespace tet::sampling_batch
