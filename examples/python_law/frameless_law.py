#!/usr/bin/python3
"""An agent program whose law is written in Python: Zhao & Zelazo's frameless law (19) in numpy.

    v_i^b = -k   sum_j P(g_ij^b) (I + Q_i^T Q_j) g*_ij           (19a)
    w_i^b = -k_w vee( sum_j (Q_j^T Q_i - Q_i^T Q_j) )            (19b)

with P(g) = I - g g^T / |g|^2, Q_i^T Q_j = R_B_Bj (the relative attitude agent i senses) and
g_ij^b = g_B (the bearing in its body frame). S. Zhao and D. Zelazo, "Bearing rigidity and
almost global bearing-only formation stabilization", IEEE TAC 61(5), 2016.

    sextant run SCENARIO --agent-program examples/python_law/frameless_law.py

runs it as every agent (docs/python.md). The sums are written term by term in the order the C++
law (common/model/src/control.cpp) adds them, element-wise in numpy (no BLAS call, whose
fused multiply-adds would round differently), so that a lockstep run with this program equals
one with sextant-agent: tests/python/test_python_law.py checks that.
"""
import numpy as np

import sextant
import sextant.agent


def times(R, x):
    """R x as the C++ law evaluates it: the columns of R weighted by x, added in order."""
    y = R[:, 0] * x[0]
    for c in range(1, len(x)):
        y = y + R[:, c] * x[c]
    return y


def dot(a, b):
    """a . b added in index order."""
    s = a[0] * b[0]
    for k in range(1, len(a)):
        s = s + a[k] * b[k]
    return s


def project(g, y):
    """P(g) y = y - g (g . y / |g|^2), the bearing's orthogonal projection (Zhao & Zelazo (2))."""
    return y - g * (dot(g, y) / dot(g, g))


def vee(W):
    """The coordinates of a skew-symmetric W: 3 in 3-D, 1 in 2-D (Zhao & Zelazo (1))."""
    if W.shape[0] == 3:
        return 0.5 * np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]])
    return np.array([0.5 * (W[1, 0] - W[0, 1])])


class FramelessLaw(sextant.agent.Controller):
    def __init__(self, spec):
        super().__init__(spec)
        if spec.law != "frameless":
            raise sextant.InputError("frameless_law.py implements law (19) only; the "
                                     f"scenario's control.law is {spec.law}")
        self.d = spec.dimension
        self.k = spec.gains.position
        self.k_w = spec.gains.orientation
        self.g_star = {t.neighbour: np.array(t.g_star) for t in spec.targets}

    def command(self, round):
        v = np.zeros(self.d)
        W = np.zeros((self.d, self.d))
        for m in round.measurements:
            g_star = self.g_star.get(m.neighbour)
            if g_star is None:
                continue  # the agent library rejects such rounds before they reach the law
            R = m.R_B_Bj
            v = v - project(m.g_B, g_star + times(R, g_star))  # (19a)
            W = W - (R.T - R)                                   # (19b)
        return self.k * v, vee(W) * self.k_w


if __name__ == "__main__":
    sextant.agent.main(FramelessLaw)
