#!/usr/bin/env python3
"""Derives the coefficients of asin_core() in detail/fast_angles.h (needs mpmath).

asin(x) = x + x t P(t) with t = x^2 on |x| <= 1/2; P is the Chebyshev interpolant of degree 12
of (asin(sqrt(t)) / sqrt(t) - 1) / t on [0, 1/4], computed in 50-digit arithmetic. The script
prints the coefficients (highest degree first) and the worst relative error of the double
evaluation against mpmath's asin on 20001 points of [0, 1/2] (about 1.2e-16).

With --float: the coefficients of asin_deg_f() in metric_kernel_float.cpp, asin in degrees as
x Q(t), Q the Chebyshev interpolant of degree 4 of (180 / pi) asin(sqrt(t)) / sqrt(t) on
[0, 1/4], rounded to float, and the worst relative error of its evaluation in float arithmetic
(every operation rounded to float, about 1.7e-7).
"""
import struct
import sys

import mpmath as mp

mp.mp.dps = 50


def p_of_t(t):
    t = mp.mpf(t)
    if t < mp.mpf("1e-20"):
        return mp.mpf(1) / 6  # the limit at t = 0
    x = mp.sqrt(t)
    return (mp.asin(x) / x - 1) / t


def q_of_t(t):
    t = mp.mpf(t)
    deg = 180 / mp.pi
    if t < mp.mpf("1e-30"):
        return deg  # the limit at t = 0
    x = mp.sqrt(t)
    return deg * mp.asin(x) / x


def to_float(v):
    return struct.unpack("f", struct.pack("f", float(v)))[0]


if "--float" in sys.argv[1:]:
    coefficients = [to_float(c) for c in mp.chebyfit(q_of_t, [0, 0.25], 5)]
    worst = 0
    for i in range(1, 20001):
        x = to_float(0.5 * i / 20000)
        t = to_float(x * x)
        q = 0.0
        for c in coefficients:
            q = to_float(q * t + c)
        ref = mp.asin(x) * 180 / mp.pi
        worst = max(worst, abs((mp.mpf(to_float(x * q)) - ref) / ref))
else:
    coefficients = [float(c) for c in mp.chebyfit(p_of_t, [0, 0.25], 13)]
    worst = 0
    for i in range(1, 20001):
        x = 0.5 * i / 20000
        t = x * x
        p = 0.0
        for c in coefficients:
            p = p * t + c
        worst = max(worst, abs((mp.mpf(x + x * t * p) - mp.asin(x)) / mp.asin(x)))
for c in coefficients:
    print(repr(c))
print("worst relative error", mp.nstr(worst, 3))
