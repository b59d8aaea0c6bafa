#!/usr/bin/python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""ExactIntegrator against arbitrary precision (issue 18).

usage: exact_against_mpmath.py CASES_BINARY

Runs CASES_BINARY (tests/exact_mpmath_cases.cpp), which prints one JSON line per case: a
transfer function, a unit distance, a crossing, and what the integrator gives. Recomputes
each case with mpmath at 50 digits, independently of the C++ code: the crossing split at
every knot it passes, on each piece σ and colour linear (the one-sided limits at a step),
J = ∫₀¹ exp(−τ(u)) du by tanh-sinh quadrature, front = 1 − J, back = J − T, the pieces
composited front to back. Asserts, for every case: no NaN; each colour channel, 1 − T
(the integrator's own, full-precision opacity) and T within 1e-12 relative, with an
absolute floor of 1e-300 where the true value underflows. Exits non-zero on any failure.
"""
import json
import math
import subprocess
import sys

import mpmath as mp

mp.mp.dps = 50
REL = mp.mpf("1e-12")
FLOOR = mp.mpf("1e-300")


def linear(knots, at, value):
    """The knot segment's linear function holding `at` (the last knot at or below `at` and
    the next one; clamped outside): the value at `value` on it."""
    i = -1
    for k, knot in enumerate(knots):
        if knot[0] <= at:
            i = k
    if i < 0:
        return knots[0][1:]
    if i == len(knots) - 1:
        return knots[-1][1:]
    s0, s1 = knots[i][0], knots[i + 1][0]
    f = (value - s0) / (s1 - s0)
    return [a + f * (b - a) for a, b in zip(knots[i][1:], knots[i + 1][1:])]


def weights(ta, tb):
    s = (ta + tb) / 2
    if s == 0:
        return mp.mpf(0), mp.mpf(0), mp.mpf(1)
    b = (tb - ta) / 2
    j = mp.quad(lambda u: mp.exp(-(ta * u + b * u * u)), [0, 1])
    t = mp.exp(-s)
    return 1 - j, j - t, t


def reference(case):
    colour = [[mp.mpf(v) for v in k] for k in case["color"]]
    opacity = [[mp.mpf(v) for v in k] for k in case["opacity"]]
    unit = mp.mpf(case["unit"])
    t0, t1, s0, s1 = (mp.mpf(v) for v in case["seg"])
    length = t1 - t0
    knots = sorted({k[0] for k in colour} | {k[0] for k in opacity})
    if s1 == s0:
        pieces = [(s0, s0, length, s0)]
    else:
        inner = [k for k in knots if min(s0, s1) < k < max(s0, s1)]
        cuts = [s0] + (inner if s1 > s0 else inner[::-1]) + [s1]
        pieces = [(a, b, length * (b - a) / (s1 - s0), (a + b) / 2)
                  for a, b in zip(cuts, cuts[1:])]
    c = [mp.mpf(0)] * 3
    trans = mp.mpf(1)
    for sa, sb, piece, mid in pieces:
        ta = max(mp.mpf(0), linear(opacity, mid, sa)[0]) / unit * piece
        tb = max(mp.mpf(0), linear(opacity, mid, sb)[0]) / unit * piece
        ca, cb = linear(colour, mid, sa), linear(colour, mid, sb)
        front, back, t = weights(ta, tb)
        c = [c[i] + trans * (front * ca[i] + back * cb[i]) for i in range(3)]
        trans *= t
    return c, trans


def rel_error(got, want):
    if math.isnan(got):
        return mp.inf
    return abs(mp.mpf(got) - want) / max(abs(want), FLOOR)


def main():
    out = subprocess.run([sys.argv[1]], check=True, capture_output=True, text=True).stdout
    cases = [json.loads(line) for line in out.splitlines() if line.strip()]
    failures = 0
    worst = {"colour": mp.mpf(0), "1-T": mp.mpf(0), "T": mp.mpf(0)}
    for n, case in enumerate(cases):
        colour, trans = reference(case)
        got = case["got"]
        errors = {"colour": max(rel_error(got[i], colour[i]) for i in range(3)),
                  "1-T": rel_error(case["opacityGot"], 1 - trans),
                  "T": rel_error(got[3], trans)}
        for key, err in errors.items():
            worst[key] = max(worst[key], err)
            if not err <= REL:
                failures += 1
                print("FAIL case %d (%s) %s: relative error %s; case %s" %
                      (n, case["group"], key, mp.nstr(err, 3), json.dumps(case)))
    print("%d cases; worst relative error: colour %s, 1 - T %s, T %s" %
          (len(cases), mp.nstr(worst["colour"], 3), mp.nstr(worst["1-T"], 3),
           mp.nstr(worst["T"], 3)))
    if len(cases) < 500:
        print("FAIL: only %d cases" % len(cases))
        failures += 1
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
