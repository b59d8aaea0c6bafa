// SPDX-License-Identifier: AGPL-3.0-or-later
// Prints ExactIntegrator's results on a grid of cases, one JSON object per line, for
// tests/exact_against_mpmath.py to recompute at 50 digits. Each line holds the transfer
// function, the unit distance and the crossing (every double to 17 digits, so that the
// script reads the very same numbers), the colour and transmittance integrate() gives,
// and the opacity (1 − T, to full relative precision) as the colour of the same crossing
// under a white transfer function with the same opacity.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "render/exact_integrator.h"

namespace {

using tet::ColorKnot;
using tet::OpacityKnot;
using tet::Segment;

void printCase(const char* group, const std::vector<ColorKnot>& ck,
               const std::vector<OpacityKnot>& ok, double unit, const Segment& seg) {
  const tet::TransferFunction tf(ck, ok);
  std::vector<ColorKnot> white;
  for (const auto& k : ck) white.push_back({k.s, glm::dvec3(1.0)});
  const tet::TransferFunction whiteTf(white, ok);
  const tet::SegmentRadiance r = tet::ExactIntegrator(tf, unit).integrate(seg);
  const tet::SegmentRadiance w = tet::ExactIntegrator(whiteTf, unit).integrate(seg);
  std::printf("{\"group\":\"%s\",\"color\":[", group);
  for (size_t i = 0; i < ck.size(); ++i)
    std::printf("%s[%.17g,%.17g,%.17g,%.17g]", i ? "," : "", ck[i].s, ck[i].rgb.r, ck[i].rgb.g,
                ck[i].rgb.b);
  std::printf("],\"opacity\":[");
  for (size_t i = 0; i < ok.size(); ++i)
    std::printf("%s[%.17g,%.17g]", i ? "," : "", ok[i].s, ok[i].alpha);
  std::printf("],\"unit\":%.17g,\"seg\":[%.17g,%.17g,%.17g,%.17g]", unit, seg.tEnter, seg.tExit,
              seg.sEnter, seg.sExit);
  std::printf(",\"got\":[%.17g,%.17g,%.17g,%.17g],\"opacityGot\":%.17g}\n", r.color.r, r.color.g,
              r.color.b, r.transmittance, w.color.g);
}

// Colours at the extremes: the front end's colour in red only, the back end's in green
// only, blue constant, so that each weight is checked on its own.
const std::vector<ColorKnot> kEndColours{{0.0, {1.0, 0.0, 0.5}}, {1.0, {0.0, 1.0, 0.5}}};

}  // namespace

int main() {
  // 1. One linear piece: every pair of depths τf, τb in {0} ∪ 1e-12 … 50, both directions.
  const std::vector<double> depths{0.0,  1e-12, 1e-10, 1e-8, 1e-6, 1e-4, 1e-3, 1e-2,
                                   0.05, 0.1,   0.2,   0.3,  0.39, 0.4,  0.41, 0.5,
                                   0.7,  1.0,   2.0,   5.0,  10.0, 20.0, 50.0};
  for (const double tauFront : depths) {
    for (const double tauBack : depths) {
      const double length = std::max({tauFront, tauBack, 1.0});
      const std::vector<OpacityKnot> ok{{0.0, tauFront / length}, {1.0, tauBack / length}};
      printCase("depths", kEndColours, ok, 1.0, Segment{0, 0.0, length, 0.0, 1.0});
      if (tauFront < tauBack)  // the same depths from the other end of the function
        printCase("depths-down", kEndColours, {{0.0, tauBack / length}, {1.0, tauFront / length}},
                  1.0, Segment{0, 2.0, 2.0 + length, 1.0, 0.0});
    }
  }
  // 2. Knots at the ends of the crossing [0.3, 0.7], inside it, just outside and just
  //    inside, and coincident knots (an opacity step and a colour step).
  const double lo = 0.3, hi = 0.7;
  const std::vector<std::vector<double>> knotSets{
      {lo, hi},
      {0.5},
      {std::nextafter(lo, 0.0), std::nextafter(hi, 1.0)},
      {std::nextafter(lo, 1.0), std::nextafter(hi, 0.0)},
      {0.35, 0.45, 0.5, 0.55, 0.65}};
  for (const double length : {1e-9, 0.01, 0.3, 1.0, 4.0, 30.0}) {
    for (const auto& knots : knotSets) {
      std::vector<OpacityKnot> ok{{0.0, 0.05}};
      std::vector<ColorKnot> ck{{0.0, {0.0, 0.0, 0.0}}};
      for (size_t i = 0; i < knots.size(); ++i) {
        ok.push_back({knots[i], 0.1 + 0.8 * double((i * 7) % 5) / 4.0});
        ck.push_back({knots[i], {double(i % 2), double((i + 1) % 2), 0.25 * double(i % 5)}});
      }
      ok.push_back({1.0, 0.9});
      ck.push_back({1.0, {1.0, 1.0, 1.0}});
      printCase("knots", ck, ok, 0.5, Segment{0, 1.0, 1.0 + length, lo, hi});
      printCase("knots-down", ck, ok, 0.5, Segment{0, 1.0, 1.0 + length, hi, lo});
    }
    const std::vector<OpacityKnot> step{{0.0, 0.0}, {0.5, 0.1}, {0.5, 0.9}, {1.0, 0.2}};
    const std::vector<ColorKnot> colourStep{
        {0.0, {1, 0, 0}}, {0.5, {1, 0, 0}}, {0.5, {0, 1, 0}}, {1.0, {0, 0, 1}}};
    printCase("step", kEndColours, step, 1.0, Segment{0, 0.0, length, lo, hi});
    printCase("step-down", kEndColours, step, 1.0, Segment{0, 0.0, length, hi, lo});
    printCase("step-from-knot", kEndColours, step, 1.0, Segment{0, 0.0, length, 0.5, hi});
    printCase("step-to-knot", kEndColours, step, 1.0, Segment{0, 0.0, length, lo, 0.5});
    printCase("colour-step", colourStep, step, 1.0, Segment{0, 0.0, length, hi, lo});
    // Constant scalar: off the knots, and on the step (the value above it).
    printCase("constant", kEndColours, step, 1.0, Segment{0, 0.0, length, 0.42, 0.42});
    printCase("constant-on-step", colourStep, step, 1.0, Segment{0, 0.0, length, 0.5, 0.5});
  }
  // 3. Scalar ranges of ±1e300.
  const std::vector<OpacityKnot> hugeOk{{-1e300, 0.0}, {0.0, 0.5}, {1e300, 1.0}};
  const std::vector<ColorKnot> hugeCk{{-1e300, {1, 0, 0}}, {1e300, {0, 1, 1}}};
  for (const double length : {1e-6, 0.5, 3.0}) {
    printCase("huge", hugeCk, hugeOk, 1.0, Segment{0, 0.0, length, -5e299, 7e299});
    printCase("huge-down", hugeCk, hugeOk, 1.0, Segment{0, 0.0, length, 1e300, -1e300});
    printCase("huge-near", hugeCk, hugeOk, 1.0, Segment{0, 0.0, length, 1e299, 1e299 * 1.5});
    printCase("huge-outside", hugeCk, hugeOk, 1.0, Segment{0, 0.0, length, -1.5e300, 1.2e300});
  }
  return 0;
}
