#!/usr/bin/env python3
"""Derive the continuous extensions (dense output) of the explicit Runge-Kutta methods of
`rk.rs` and print them as Rust data (`dense_tables.rs`).

    python3 tools/dense_coefficients.py > src/integrate/dense_tables.rs && cargo fmt

(diagnostics quoted in dense.rs go to stderr)

Needs sympy (exact rational arithmetic); about 30 s. The Rust tests re-check every order
condition of the printed tables independently (tests/integrate_dense_events.rs), so the
tables do not depend on trusting this script.

Method (Butcher's rooted-tree order conditions for a continuous Runge-Kutta method,
Hairer-Norsett-Wanner, Solving ODEs I, section II.6, Theorem 6.1): the extension
u(theta) = y0 + h * sum_i b_i(theta) k_i has order p* (local error O(h^{p*+1}) for every
theta in [0, 1]) iff sum_i b_i(theta) Phi_i(t) = theta^rho(t) / gamma(t) for every tree t
with rho(t) <= p*. The stages are the method's own, then the FSAL stage f(t + h, y1) (free:
it is the next step's first stage), then extra stages evaluated on a lower-order extension
("bootstrapping", Enright, Jackson, Norsett & Thomsen, "Interpolants for Runge-Kutta
formulas", ACM TOMS 12 (1986) 193-218): a stage at node sigma whose A-row is the weights of
an order-q extension at theta = sigma has stage order q, which lets the weights reach a
higher order. Where the order conditions leave freedom, the free part is fixed by least
squares on the next order's error coefficients (1/sigma(t)) (Phi(t) - theta^rho/gamma(t))
(Butcher's error expansion), pointwise in theta; this makes b(1) equal the method's b (the
method's weights have zero next-order error), so the dense output is continuous.

Result:
* RK4: cubic Hermite (y0, f0, y1, f1) written in stage form, order 3.
* RKF45 (6 stages + FSAL): free extension of order 4 (order 5 is impossible with these
  stages), degree 5 in theta.
* RK6 (Butcher, 7 stages + FSAL): the free extensions reach order 4 only; one extra stage at
  sigma = 1/2 (on the order-4 extension) gives order 5, degree 5.
* RKF78 (13 stages + FSAL): the free extensions reach order 5; two stages at 1/3, 2/3 on the
  order-5 extension give order 6, three more at 1/4, 1/2, 3/4 on the order-6 extension give
  order 7, degree 8.
"""
import itertools
import functools
import sys
from collections import Counter

from sympy import Matrix, Rational as R, symbols, Poly, expand, factorial


# ----------------------------------------------------------------------------- trees
@functools.lru_cache(None)
def trees(n):
    """Rooted trees with n vertices, each a sorted tuple of its children."""
    if n == 1:
        return ((),)
    out = set()

    def parts(m, largest):
        if m == 0:
            yield []
            return
        for s in range(min(m, largest), 0, -1):
            for rest in parts(m - s, s):
                yield [s] + rest

    for p in parts(n - 1, n - 1):
        for combo in itertools.product(*[trees(s) for s in p]):
            out.add(tuple(sorted(combo)))
    return tuple(sorted(out))


def rho(t):
    return 1 + sum(rho(u) for u in t)


def gamma(t):
    g = rho(t)
    for u in t:
        g *= gamma(u)
    return g


def symmetry(t):
    s = 1
    for u, m in Counter(t).items():
        s *= symmetry(u) ** m * factorial(m)
    return s


def stage_weights(t, A, s):
    v = [R(1)] * s
    for u in t:
        gu = stage_weights(u, A, s)
        v = [v[i] * sum(A[i][j] * gu[j] for j in range(s)) for i in range(s)]
    return v


# ----------------------------------------------------------------------------- tableaus
def lower(rows, s):
    A = [[R(0)] * s for _ in range(s)]
    for i, r in enumerate(rows):
        for j, v in enumerate(r):
            A[i][j] = R(v)
    return A


RK4 = dict(
    name="RK4",
    a=[[], [R(1, 2)], [0, R(1, 2)], [0, 0, 1]],
    b=[R(1, 6), R(1, 3), R(1, 3), R(1, 6)],
)
RKF45 = dict(
    name="RKF45",
    a=[
        [],
        [R(1, 4)],
        [R(3, 32), R(9, 32)],
        [R(1932, 2197), R(-7200, 2197), R(7296, 2197)],
        [R(439, 216), -8, R(3680, 513), R(-845, 4104)],
        [R(-8, 27), 2, R(-3544, 2565), R(1859, 4104), R(-11, 40)],
    ],
    b=[R(16, 135), 0, R(6656, 12825), R(28561, 56430), R(-9, 50), R(2, 55)],
)
RK6 = dict(
    name="RK6",
    a=[
        [],
        [R(1, 3)],
        [0, R(2, 3)],
        [R(1, 12), R(1, 3), R(-1, 12)],
        [R(-1, 16), R(9, 8), R(-3, 16), R(-3, 8)],
        [0, R(9, 8), R(-3, 8), R(-3, 4), R(1, 2)],
        [R(9, 44), R(-9, 11), R(63, 44), R(18, 11), 0, R(-16, 11)],
    ],
    b=[R(11, 120), 0, R(27, 40), R(27, 40), R(-4, 15), R(-4, 15), R(11, 120)],
)
RKF78 = dict(
    name="RKF78",
    a=[
        [],
        [R(2, 27)],
        [R(1, 36), R(1, 12)],
        [R(1, 24), 0, R(1, 8)],
        [R(5, 12), 0, R(-25, 16), R(25, 16)],
        [R(1, 20), 0, 0, R(1, 4), R(1, 5)],
        [R(-25, 108), 0, 0, R(125, 108), R(-65, 27), R(125, 54)],
        [R(31, 300), 0, 0, 0, R(61, 225), R(-2, 9), R(13, 900)],
        [2, 0, 0, R(-53, 6), R(704, 45), R(-107, 9), R(67, 90), 3],
        [R(-91, 108), 0, 0, R(23, 108), R(-976, 135), R(311, 54), R(-19, 60), R(17, 6), R(-1, 12)],
        [R(2383, 4100), 0, 0, R(-341, 164), R(4496, 1025), R(-301, 82), R(2133, 4100),
         R(45, 82), R(45, 164), R(18, 41)],
        [R(3, 205), 0, 0, 0, 0, R(-6, 41), R(-3, 205), R(-3, 41), R(3, 41), R(6, 41), 0],
        [R(-1777, 4100), 0, 0, R(-341, 164), R(4496, 1025), R(-289, 82), R(2193, 4100),
         R(51, 82), R(33, 164), R(12, 41), 0, 1],
    ],
    b=[0, 0, 0, 0, 0, R(34, 105), R(9, 35), R(9, 35), R(9, 280), R(9, 280), 0, R(41, 840),
       R(41, 840)],
)


def with_fsal(T):
    """The method's stages plus the FSAL stage f(t + h, y0 + h sum b_i k_i)."""
    rows = [list(r) for r in T["a"]] + [list(T["b"])]
    s = len(rows)
    return lower(rows, s), s


def add_stage(A, s, row):
    B = [[R(0)] * (s + 1) for _ in range(s + 1)]
    for i in range(s):
        for j in range(s):
            B[i][j] = A[i][j]
    for j, v in enumerate(row):
        B[s][j] = v
    return B, s + 1


# ----------------------------------------------------------------------------- solving
theta = symbols("theta")


def conditions(A, s, lo, hi, th):
    rows, rhs, wt = [], [], []
    for n in range(lo, hi + 1):
        for t in trees(n):
            rows.append(stage_weights(t, A, s))
            rhs.append(th ** n / gamma(t))
            wt.append(R(1, symmetry(t)))
    return Matrix(rows), Matrix(rhs), Matrix.diag(*wt)


def weights(A, s, p, th):
    """Weights meeting every order <= p condition at th; the free part minimises the
    (1/sigma)-weighted order p+1 error coefficients (least squares, minimum norm)."""
    G, r, _ = conditions(A, s, 1, p, th)
    sol, params = G.gauss_jordan_solve(r)
    if not params:
        return sol
    x0 = sol.subs({q: 0 for q in params})
    N = Matrix.hstack(*[sol.diff(q) for q in params])
    H, rh, W = conditions(A, s, p + 1, p + 1, th)
    HN = W * H * N
    pv = HN.pinv() * (W * rh - W * H * x0)
    return (x0 + N * pv).applyfunc(expand)


def hermite_rk4():
    """Cubic Hermite through (y0, h f0, y1, h f1) in stage form:
    b_i(theta) = h01(theta) b_i + [i = 1] h10(theta), b_fsal = h11(theta)."""
    A, s = with_fsal(RK4)
    h01 = 3 * theta ** 2 - 2 * theta ** 3
    h10 = theta - 2 * theta ** 2 + theta ** 3
    h11 = theta ** 3 - theta ** 2
    b = [h01 * R(bi) for bi in RK4["b"]] + [h11]
    b[0] += h10
    return A, s, Matrix([expand(e) for e in b])


def derive(T, p, extra):
    """extra: list of (order of the extension the stage is evaluated on, node sigma)."""
    A, s = with_fsal(T)
    nodes = []
    for q, sigma in extra:
        row = list(weights(A, s, q, sigma))
        A, s = add_stage(A, s, row)
        nodes.append(sigma)
    return A, s, weights(A, s, p, theta), nodes


def check(name, A, s, b, p, bmethod):
    # b(0) = 0, b(1) = method weights, every condition of order <= p, not all of p + 1
    assert all(e.subs(theta, 0) == 0 for e in b), name
    full = list(bmethod) + [0] * (s - len(bmethod))
    assert [e.subs(theta, 1) for e in b] == [R(x) for x in full], name
    for tv in (R(1, 7), R(1, 2), R(5, 6)):
        G, r, _ = conditions(A, s, 1, p, tv)
        assert all(x == 0 for x in G * b.subs(theta, tv) - r), name
        H, rh, _ = conditions(A, s, p + 1, p + 1, tv)
        assert any(x != 0 for x in H * b.subs(theta, tv) - rh), name


# ----------------------------------------------------------------------------- output
def lit(x):
    v = float(x)
    return repr(v) if v != 0 else "0.0"


def rational(x):
    x = R(x)
    return f"{x.p}.0 / {x.q}.0" if x.q != 1 else f"{x.p}.0"


def emit(const, doc, tab, order, A, s, b, nodes, base):
    polys = [Poly(e, theta) for e in b]
    deg = max(q.degree() for q in polys)
    print("\n".join(f"/// {line}" if line else "///" for line in doc))
    print(f"pub const {const}: DenseRk = DenseRk {{")
    print(f"    tab: &{tab},")
    print(f"    order: {order},")
    print(f"    c_extra: &[{', '.join(rational(x) for x in nodes)}],")
    print("    a_extra: &[")
    for i in range(base, s):
        print(f"        &[{', '.join(lit(A[i][j]) for j in range(i))}],")
    print("    ],")
    print("    b: &[")
    for q in polys:
        print(f"        &[{', '.join(lit(q.coeff_monomial(theta ** k)) for k in range(1, deg + 1))}],")
    print("    ],")
    print("};")
    print()


def error_norm(A, s, b, p, th):
    """Norm of the (1/sigma)-weighted order-p error coefficients of weights b at theta."""
    H, rh, W = conditions(A, s, p, p, th)
    return float((W * (H * b - rh)).norm())


def report(name, A, s, b, p, bhat):
    """Diagnostics quoted in dense.rs (to stderr): the extension's order p+1 error coefficients
    (max over theta) against those of the step's error estimate (b - bhat), and the weights'
    coefficient sums (round-off amplification)."""
    if bhat is not None:
        full = Matrix(list(bhat) + [0] * (s - len(bhat)))
        est = error_norm(A, s, full, p + 1, 1)
        ext = max(error_norm(A, s, b.subs(theta, R(j, 20)), p + 1, R(j, 20)) for j in range(1, 20))
        print(f"{name}: order-{p + 1} error coefficients, extension / embedded = {ext / est:.3f}",
              file=sys.stderr)
    polys = [Poly(e, theta) for e in b]
    csum = max(sum(abs(float(c)) for c in q.all_coeffs()) for q in polys)
    lebesgue = max(sum(abs(float(e.subs(theta, R(j, 100)))) for e in b) for j in range(101))
    print(f"{name}: max coefficient sum {csum:.4g}, max_theta sum_i |b_i(theta)| {lebesgue:.3f}",
          file=sys.stderr)


def main():
    out = []
    A, s, b = hermite_rk4()
    check("RK4", A, s, b, 3, RK4["b"])
    out.append(("RK4_DENSE", [
        "RK4: the cubic Hermite interpolant through `y0, f0, y1, f1` (HNW I, section II.6),",
        "written in stage form (`f1` is the FSAL stage). Order 3: local error",
        "`h^4/384 y''''` at the midpoint, the same O(h^4) as RK4's global error.",
    ], "RK4", 3, A, s, b, [], s))
    A, s, b, nodes = derive(RKF45, 4, [])
    check("RKF45", A, s, b, 4, RKF45["b"])
    report("RKF45", A, s, b, 4, [R(25, 216), 0, R(1408, 2565), R(2197, 4104), R(-1, 5), 0])
    out.append(("RKF45_DENSE", [
        "RKF45: free continuous extension of order 4 from the six stages and the FSAL stage",
        "(no extra evaluation; order 5 is impossible with these stages). Derived from the",
        "order conditions, free parameter by least squares on the order-5 error",
        "coefficients (see `dense_coefficients.py`).",
    ], "RKF45", 4, A, s, b, nodes, s))
    A, s, b, nodes = derive(RK6, 5, [(4, R(1, 2))])
    check("RK6", A, s, b, 5, RK6["b"])
    report("RK6", A, s, b, 5, None)
    out.append(("RK6_DENSE", [
        "Butcher's RK6: order 5 with one extra stage at `theta = 1/2`, evaluated on the",
        "order-4 free extension (bootstrapping, Enright-Jackson-Norsett-Thomsen 1986).",
        "The free extensions of these stages reach order 4 only.",
    ], "RK6_BUTCHER", 5, A, s, b, nodes, 8))
    A, s, b, nodes = derive(RKF78, 7, [(5, R(1, 3)), (5, R(2, 3)), (6, R(1, 4)), (6, R(1, 2)),
                                      (6, R(3, 4))])
    check("RKF78", A, s, b, 7, RKF78["b"])
    report("RKF78", A, s, b, 7, [R(41, 840), 0, 0, 0, 0, R(34, 105), R(9, 35), R(9, 35), R(9, 280),
                                 R(9, 280), R(41, 840), 0, 0])
    out.append(("RKF78_DENSE", [
        "RKF78: order 7 with five extra stages: two at `theta = 1/3, 2/3` on the order-5 free",
        "extension (giving order 6), three at `1/4, 1/2, 3/4` on that order-6 extension",
        "(bootstrapping, Enright-Jackson-Norsett-Thomsen 1986).",
    ], "RKF78", 7, A, s, b, nodes, 14))
    print("// @generated by tools/dense_coefficients.py: do not edit by hand.")
    print("//! Continuous-extension tables of the explicit Runge-Kutta methods (see `dense.rs`).")
    print("//!")
    print("//! Generated by `dense_coefficients.py` from Butcher's order conditions; every")
    print("//! condition is re-checked by `tests/integrate_dense_events.rs`.")
    print()
    print("use super::dense::DenseRk;")
    print("use super::rk::{RK4, RK6_BUTCHER, RKF45, RKF78};")
    print()
    for item in out:
        emit(*item)


if __name__ == "__main__":
    sys.setrecursionlimit(10000)
    main()
