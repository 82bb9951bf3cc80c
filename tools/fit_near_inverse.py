#!/usr/bin/env python3
"""The quartic that starts deform's L/l near a bond's length (include/orthopd/law/law.hpp).

With q = (l/L)^2, L/l = q^(-1/2). This fits a quartic p(u) in u = 1 - q to
(1 - u)^(-1/2) with the smallest largest relative error over the band l/L in
[0.975, 1.025] (Lawson's iteration of weighted least squares on Chebyshev points, where u
keeps the fit well conditioned), writes it as a quartic in q (exactly, then rounded: law.hpp
evaluates it from q, one operation sooner), and prints those coefficients as law.hpp writes
them, the largest relative error of the rounded quartic and that error after one Newton
step (3/2 e^2): it has to stay below 1e-16.

With --single, the quartic of the mixed-precision kernel (include/orthopd/law/law_single.hpp):
h(p) = (1 - (1 + p)^(-1/2)) / p over the same band in p = q - 1, fitted the same way, and the
largest relative error of g = p h(p) evaluated in single precision as the kernel does (Estrin's
scheme, every operation rounded to a float).

    python3 tools/fit_near_inverse.py [--single]
"""
import sys
from fractions import Fraction
from math import comb

import numpy as np

LOW, HIGH, DEGREE = 0.975, 1.025, 4
u_min, u_max = 1 - HIGH**2, 1 - LOW**2


def target(u):
    return (1 - u) ** -0.5


def fit(degree, points=4001, iterations=400):
    u = np.cos(np.linspace(0, np.pi, points)) * (u_max - u_min) / 2 + (u_max + u_min) / 2
    basis = np.vander(u, degree + 1, increasing=True)
    scale = 1 / target(u)  # relative error
    weight = np.full(points, 1 / points)
    for _ in range(iterations):
        root = np.sqrt(weight) * scale
        coef = np.linalg.lstsq(basis * root[:, None], target(u) * root, rcond=None)[0]
        error = np.abs(basis @ coef * scale - 1)
        weight = weight * error
        weight /= weight.sum()
    return coef


def in_q(coef_u):
    """p(1 - q) as coefficients of q^j, exactly from the doubles, then rounded."""
    exact = [Fraction(float(c)) for c in coef_u]
    return [float(sum(exact[i] * comb(i, j) * (-1) ** j for i in range(j, len(exact)))) for j in range(len(exact))]


def h_of(p):
    """(1 - (1 + p)^(-1/2)) / p, its limit 1/2 - 3p/8 near 0."""
    small = np.abs(p) < 1e-6
    safe = np.where(small, 1.0, p)
    return np.where(small, 0.5 - 0.375 * p, (1 - (1 + safe) ** -0.5) / safe)


def fit_single(degree=DEGREE, points=4001, iterations=400):
    p = np.cos(np.linspace(0, np.pi, points)) * (HIGH**2 - LOW**2) / 2 + (HIGH**2 + LOW**2) / 2 - 1
    basis = np.vander(p, degree + 1, increasing=True)
    t = h_of(p)
    weight = np.full(points, 1 / points)
    for _ in range(iterations):
        root = np.sqrt(weight) / t
        coef = np.linalg.lstsq(basis * root[:, None], t * root, rcond=None)[0]
        weight = weight * np.abs(basis @ coef / t - 1)
        weight /= weight.sum()
    return coef


def g_single(coef, p):
    """g = p h(p) as the kernel evaluates it: floats, Estrin's scheme."""
    f = np.float32
    c = [f(x) for x in coef]
    p2 = f(p * p)
    return f(p * f(f(f(c[0] + f(c[1] * p)) + f(f(c[2] + f(c[3] * p)) * p2)) + f(c[4] * f(p2 * p2))))


def main_single():
    coef = fit_single()
    p = np.linspace(LOW**2 - 1, HIGH**2 - 1, 1_000_001)
    fit_error = np.max(np.abs(np.vander(p, DEGREE + 1, increasing=True) @ coef / h_of(p) - 1))
    pf = p.astype(np.float32)
    exact = 1 - (1 + pf.astype(np.float64)) ** -0.5
    nonzero = exact != 0
    g = g_single(coef, pf).astype(np.float64)
    error = np.max(np.abs(g[nonzero] / exact[nonzero] - 1))
    print("near_stretch_quartic = {" + ", ".join(repr(float(c)) for c in coef) + "}")
    print(f"largest relative error of h {fit_error:.3g}; of g in single precision {error:.3g}")


def main():
    if sys.argv[1:] == ["--single"]:
        return main_single()
    coef = in_q(fit(DEGREE))
    q = np.linspace(LOW**2, HIGH**2, 1_000_001)
    error = np.max(np.abs(np.vander(q, DEGREE + 1, increasing=True) @ np.array(coef) * np.sqrt(q) - 1))
    print("near_inverse_quartic = {" + ", ".join(repr(c) for c in coef) + "}")
    print(f"largest relative error {error:.3g}; after one Newton step {1.5 * error**2:.3g}")


if __name__ == "__main__":
    main()
