#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Where the seed's 4-6PN quasi-circular add-ons (Eq. dxdtT4_byho) come from, and how far they are
from the complete comparable-mass 4PN and 4.5PN TaylorT4 terms known since 2023.

TaylorT4: M dx/dt = -F/(dE/dx) = (64/5) eta x^5 * Fb(x) / (eps + x eps'), with E = -(M eta x/2) eps(x)
and F = (32/5) eta^2 x^5 Fb(x); the add-ons are the x^4 ... x^6 coefficients of the re-expanded ratio.

1. The seed's a_k, rebuilt: eps = PN energy through 3PN (complete in eta) + Schwarzschild eps at
   4-6PN (eta^0) + eta*(alpha0 + 448/15 ln x) x^4 + eta*(alpha1 - 4988/35 ln x) x^5
   + eta*(alpha2 + alpha3 ln x) x^6 (the self-force energy with the Barausse et al. 2012 fit
   constants and the known 4PN/5PN logarithms); Fb = PN flux through 3.5PN (complete in eta) +
   test-particle flux at 4PN and 4.5PN (Tagoshi & Sasaki 1994). The 5-6PN test-particle flux
   enters only the eta^0 parts of a5..a6 (and a6's eta part through F5), so the eta-dependent
   parts of a4, a9/2, a5 and a11/2 are compared exactly.
2. The complete 4PN and 4.5PN coefficients: Fb through 4.5PN from Blanchet, Faye, Henry,
   Larrouturou & Trestini 2023 (arXiv:2304.11186, Eq. 6.11) and eps through 4PN from Blanchet,
   Living Rev. Rel. 17, 2 (2014), Eq. (233). These are what `a_coefficients_4_4p5pn_complete` in
   src/waveform/ax/radiation.rs transcribes (its unit test checks the spot values printed here).

Usage (sympy; /opt/lalenv/bin/python has it):
    python benches/studies/ax_6pn_coefficients.py [--reference PATH-TO-EQUATION-NOTES.md] \
        [--out results/ax_6pn_coefficients.txt]
"""
import argparse
import math
import re

import sympy as sp

R = sp.Rational
pi, g = sp.pi, sp.EulerGamma
L2, L3 = sp.log(2), sp.log(3)
eta, lx, v = sp.symbols("eta lx v")  # lx = ln x, v = sqrt(x)
a0, a1, a2, a3 = sp.symbols("alpha0 alpha1 alpha2 alpha3")
ALPHAS = {a0: 153.8803, a1: -55.13, a2: 588, a3: -1144}

# PN binding energy eps_k (E = -(M eta x / 2) sum eps_k x^k), Blanchet LRR 2014 Eq. (233)
EPS_PN = [
    1,
    -R(3, 4) - eta / 12,
    -R(27, 8) + R(19, 8) * eta - eta**2 / 24,
    -R(675, 64) + (R(34445, 576) - R(205, 96) * pi**2) * eta - R(155, 96) * eta**2 - R(35, 5184) * eta**3,
]
EPS4_COMPLETE = (
    -R(3969, 128)
    + (-R(123671, 5760) + R(9037, 1536) * pi**2 + R(896, 15) * g + R(448, 15) * (4 * L2 + lx)) * eta
    + (-R(498449, 3456) + R(3157, 576) * pi**2) * eta**2
    + R(301, 1728) * eta**3
    + R(77, 31104) * eta**4
)
# normalised flux Fb_k (coefficient of v^k); 0-3.5PN Blanchet LRR 2014 Eq. (314)
FLUX_PN = {
    0: 1,
    2: -R(1247, 336) - R(35, 12) * eta,
    3: 4 * pi,
    4: -R(44711, 9072) + R(9271, 504) * eta + R(65, 18) * eta**2,
    5: (-R(8191, 672) - R(583, 24) * eta) * pi,
    6: R(6643739519, 69854400) + R(16, 3) * pi**2 - R(1712, 105) * g - R(856, 105) * (4 * L2 + lx)
    + (-R(134543, 7776) + R(41, 48) * pi**2) * eta - R(94403, 3024) * eta**2 - R(775, 324) * eta**3,
    7: (-R(16285, 504) + R(214745, 1728) * eta + R(193385, 3024) * eta**2) * pi,
}
F4_TP = (
    -R(323105549467, 3178375200) + R(232597, 4410) * g - R(1369, 126) * pi**2 + R(39931, 294) * L2
    - R(47385, 1568) * L3 + R(232597, 8820) * lx
)
F45_TP = (R(265978667519, 745113600) - R(6848, 105) * g - R(13696, 105) * L2 - R(3424, 105) * lx) * pi
# comparable-mass parts of the 4PN and 4.5PN flux (arXiv:2304.11186 Eq. 6.11)
F4_ETA = (
    (R(20739, 245) * lx - R(1452202403629, 1466942400) - R(267127, 4608) * pi**2 + R(41478, 245) * g
     + R(47385, 392) * L3 + R(479062, 2205) * L2) * eta
    + (R(1607125, 6804) - R(3157, 384) * pi**2) * eta**2 + R(6875, 504) * eta**3 + R(5, 6) * eta**4
)
F45_ETA = ((R(41, 12) * pi**3 + R(2062241, 22176) * pi) * eta - R(133112905, 290304) * pi * eta**2
           - R(3719141, 38016) * pi * eta**3)


def schwarzschild_eps(n):
    """eps_k of E/mu = (1 - 2x)/sqrt(1 - 3x) - 1 = -(x/2) eps(x), k < n."""
    xs = sp.symbols("xs")
    s = sp.series(-2 / xs * ((1 - 2 * xs) / sp.sqrt(1 - 3 * xs) - 1), xs, 0, n).removeO()
    return [s.coeff(xs, k) for k in range(n)]


def t4_coefficients(eps, eps_log, flux, order):
    """Coefficients of v^k, k <= order, of Fb/(eps + x eps'). eps: {k: eps_k} (may hold lx);
    eps_log: {k: c} for the extra x d/dx acting on a c x^k lx term (adds c x^k)."""
    den = sum((k + 1) * c * v ** (2 * k) for k, c in eps.items()) + sum(c * v ** (2 * k) for k, c in eps_log.items())
    num = sum(c * v**k for k, c in flux.items())
    ser = sp.series(num / den, v, 0, order + 1).removeO()
    return {k: sp.expand(ser.coeff(v, k)) for k in range(order + 1)}


def seed_coefficients(path):
    text = open(path, encoding="utf-8").read()
    block = re.search(r"```text\n(a4 = .*?)```", text, re.S).group(1)
    loc = {"alpha0": a0, "alpha1": a1, "alpha2": a2, "alpha3": a3, "eta": eta, "x": sp.exp(lx), "pi": pi,
           "EulerGamma": g, "log": sp.log, "Zeta3": sp.zeta(3)}
    out = {}
    for line in block.strip().splitlines():
        name, expr = line.split(" = ", 1)
        e = sp.sympify(expr, locals=loc)
        out[name] = sp.expand(sp.expand_log(e, force=True).subs(sp.log(sp.exp(lx)), lx))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--reference", required=True,
                    help="the equation notes whose table of the seed's a_k coefficients is parsed")
    ap.add_argument("--out", default="results/ax_6pn_coefficients.txt")
    args = ap.parse_args()
    lines = []
    say = lambda s="": (print(s), lines.append(s))

    seed = seed_coefficients(args.reference)
    es = schwarzschild_eps(7)
    f5, f55, f6, c5 = sp.symbols("F5 F55 F6 c5")
    eps = {1: EPS_PN[1], 2: EPS_PN[2], 3: EPS_PN[3], 4: es[4] + eta * (a0 + R(448, 15) * lx),
           5: es[5] + eta * (a1 + c5 * lx), 6: es[6] + eta * (a2 + a3 * lx), 0: 1}
    eps_log = {4: eta * R(448, 15), 5: eta * c5, 6: eta * a3}
    flux = dict(FLUX_PN)
    flux.update({8: F4_TP, 9: F45_TP, 10: f5, 11: f55, 12: f6})
    rebuilt = t4_coefficients(eps, eps_log, flux, 12)
    say("1. The seed's a_k rebuilt from (PN 3PN energy + Schwarzschild + self-force alpha_i with the 4PN log 448/15")
    say("   and a 5PN log c5) and (PN 3.5PN flux + test-particle 4PN, 4.5PN flux; F5, F55, F6 unknown, eta^0):")
    say("   eta-dependent part of (printed seed - rebuilt):")
    for name, k in [("a4", 8), ("a9_2", 9), ("a5", 10), ("a11_2", 11)]:
        d = sp.expand(seed[name] - rebuilt[k])
        d_eta = sp.expand(d - d.subs(eta, 0))
        d_eta = sp.expand(d_eta.subs(c5, -R(4988, 35)))
        say(f"   {name:6s}: {sp.collect(d_eta, [eta, lx])}   (with c5 = -4988/35)")
    say("   -> a4, a9/2, a11/2: exact. a5: the seed has an extra eta^2 (1904/15)(6 ln x + 1), about 0.4 % of")
    say("      M dx/dt at eta = 1/4, x = 0.15 (not changed in the model).")
    say()

    eps_c = {0: 1, 1: EPS_PN[1], 2: EPS_PN[2], 3: EPS_PN[3], 4: EPS4_COMPLETE}
    flux_c = dict(FLUX_PN)
    flux_c.update({8: F4_TP + F4_ETA, 9: F45_TP + F45_ETA})
    comp = t4_coefficients(eps_c, {4: eta * R(448, 15)}, flux_c, 9)
    say("2. Complete 4PN and 4.5PN TaylorT4 coefficients (flux: arXiv:2304.11186 Eq. 6.11; energy: LRR 2014 Eq. 233):")
    for name, k in [("a4", 8), ("a9_2", 9)]:
        poly = sp.Poly(comp[k], eta)
        for (p,), c in sorted(poly.terms()):
            say(f"   {name} eta^{p}: {sp.expand(c)}")
    for name, k in [("a4", 8), ("a9_2", 9)]:
        d0 = sp.simplify((comp[k] - seed[name]).subs(eta, 0))
        say(f"   {name}: complete - seed at eta = 0: {d0}")
    say()
    say("3. The 4-4.5PN add-on relative to the 3.5PN TaylorT4 bracket (seed's a4 + a9/2 vs complete):")
    say("   eta     x     3.5PN bracket  seed a4   complete a4  seed a9/2  complete a9/2  seed add-on  complete add-on")
    base = t4_coefficients(eps_c, {}, FLUX_PN, 7)
    for et in [0.25, 0.16, 0.0826]:
        for xv in [0.1, 0.15, 0.2]:
            sub = {eta: et, lx: math.log(xv), **ALPHAS}
            t35 = float(sum(base[k].subs(sub) * xv ** (k / 2) for k in range(8)))
            s4, s92 = float(seed["a4"].subs(sub)), float(seed["a9_2"].subs(sub))
            c4, c92 = float(comp[8].subs(sub)), float(comp[9].subs(sub))
            ss = (s4 * xv**4 + s92 * xv**4.5) / t35 * 100
            cc = (c4 * xv**4 + c92 * xv**4.5) / t35 * 100
            say(f"   {et:<7} {xv:<5} {t35:13.4f}  {s4:8.2f}  {c4:11.2f}  {s92:9.2f}  {c92:13.2f}  {ss:+10.1f} %  {cc:+13.1f} %")
    with open(args.out, "w", encoding="utf-8") as f:
        f.write("# written by benches/studies/ax_6pn_coefficients.py\n")
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
