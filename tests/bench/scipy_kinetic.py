#!/usr/bin/env python3
"""scipy_kinetic.py -- the peer a Python user would pick: scipy's solve_ivp on the same
right-hand side as the kinetic model (gel system, docs/models.md §5, hexagonal start), timed beside
the C model. A benchmark, never a test: it runs only where python3-scipy is installed.

Usage: tests/bench/scipy_kinetic.py BUILD_DIR [N ...]   (default N = 1024 4096)
SCIPY_METHODS=RK45 runs only RK45 (LSODA's finite-difference Jacobian costs n_max right-hand
sides each time: hours at 4096).
For each N it prints scipy's RK45 and LSODA seconds to t = 0.9 at rtol 1e-8, atol 1e-12, the
C model's seconds (rk8pd and cvode, from BUILD_DIR/bench_kinetic time), the ratios, and the
largest difference of u_3..u_20 and G between scipy's RK45 and the C model's rk8pd."""
import os
import subprocess
import sys
import time

try:
    import numpy as np
    from scipy.integrate import solve_ivp
    from scipy.signal import fftconvolve
except ImportError:
    print("python3-scipy is not installed: nothing to compare")
    sys.exit(0)

SING_EPS = 1e-6


def face(S, w3, g, with_gel):
    """Face-merge coefficients (cC, cF, c3, cG) with side mass S + g in the pool."""
    St = S + g if with_gel else S
    p3 = w3 / St
    Z = 1 - p3 * p3
    cC = 1 / (Z * St * St)
    c3 = 2 * p3 * p3 / Z
    if not with_gel:
        return cC, 2 / (Z * St), c3, 0.0
    b = g / St + g / S
    pg = g / St
    return cC, (2 * (1 - pg) + b) / (Z * St), c3, b / (Z * St)


def rhs(t, y, n):
    """y[0] = G, y[1] = cells lost, y[k - 1] = u_k for k = 3..N (the C model's layout)."""
    N = len(y)
    u = y[2:]
    w = n * u
    S = w.sum()
    G = max(y[0], 0.0)
    w3 = w[0]
    if not (S > 0) or not (S - w3 > SING_EPS * (S + G)):
        raise ValueError("singular state")
    Sv = S - w3
    E = Sv + G
    peg = G / E
    ce = (2 - peg + G / Sv) / E
    dGe = -peg * (2 - peg)
    q = (Sv / E) ** 2
    k1 = face(S, w3, G, True)
    k0 = face(S, w3, G, False)
    cC, cF, c3, cG = (q * a + (1 - q) * b for a, b in zip(k1, k0))
    cG = q * k1[3]
    conv = fftconvolve(w, w)  # conv[i + j] = sum w_(i+3) w_(j+3): index k - 6 for sides k
    C = conv[1 : N - 1]  # C_n = (w*w)_(n+4): conv index n - 2, n = 3..N
    edge = np.zeros(N - 2)
    edge[:-1] = w[1:]
    edge[1:] -= w[1:]
    f = np.empty(N)
    f[2:] = cC * C - cF * w + ce * edge
    f[2] += c3
    # side and cell mass of sol-sol products above N: ordered pairs with i + j - 4 > N
    total_pairs = S * S
    inside = conv[: N + 4 - 6 + 1].sum()  # pairs with i + j <= N + 4
    sides = np.arange(6, len(conv) + 6, dtype=float)
    T = (conv * (sides - 4))[N + 4 - 6 + 1 :].sum()
    Tc = total_pairs - inside
    m2 = (n * w).sum()
    f[0] = dGe + cG * (m2 - 4 * S) + cC * T
    f[1] = cC * Tc
    return f


def solve(N, method):
    y0 = np.zeros(N)
    y0[5] = 1.0  # u_6 = 1
    n = np.arange(3, N + 1, dtype=float)
    t0 = time.process_time()
    sol = solve_ivp(rhs, (0, 0.9), y0, method=method, rtol=1e-8, atol=1e-12, args=(n,))
    return time.process_time() - t0, sol


def c_model(build, N, stepper):
    out = subprocess.run([f"{build}/bench_kinetic", "time", str(N), stepper], check=True,
                         capture_output=True, text=True).stdout.split()
    return float(out[0]), np.array([float(v) for v in out[1:]])


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        sys.exit(2)
    build = sys.argv[1]
    methods = os.environ.get("SCIPY_METHODS", "RK45,LSODA").split(",")
    for N in [int(a) for a in sys.argv[2:]] or [1024, 4096]:
        rk, sol = solve(N, "RK45")
        c8, u8 = c_model(build, N, "rk8pd")
        cv, _ = c_model(build, N, "cvode")
        y = sol.y[:, -1]
        diff = max(abs(y[0] - u8[0]), np.abs(y[2:20] - u8[1:19]).max())
        line = (f"n_max {N}: scipy RK45 {rk:.2f} s ({sol.status=}); C rk8pd {c8:.3f} s, cvode "
                f"{cv:.3f} s; RK45/rk8pd {rk / c8:.0f}x, RK45/cvode {rk / cv:.0f}x")
        if "LSODA" in methods:
            ls, _ = solve(N, "LSODA")
            line += f"; LSODA {ls:.2f} s, LSODA/cvode {ls / cv:.0f}x"
        print(f"{line}; max |RK45 - rk8pd| {diff:.2g}", flush=True)


if __name__ == "__main__":
    main()
