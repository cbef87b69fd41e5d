# SPDX-License-Identifier: GPL-3.0-or-later
"""What the study scripts share: the overlap of two time series (same sample rate, starting at
sample 0), zero-padded to a power of two with 2 s to spare, aLIGO ZDHP, maximised over t_c and
phi_c by pycbc.filter.match; and h+ of an eccentric family from the fitfactor binary."""

import os
import subprocess
import tempfile

import numpy as np
from pycbc.filter import match
from pycbc.psd import aLIGOZeroDetHighPower
from pycbc.types import TimeSeries


def zdhp_overlap(a, b, sample_rate, f_lower):
    n = 1
    while n < max(len(a), len(b)) + int(2 * sample_rate):
        n *= 2
    ta, tb = TimeSeries(np.zeros(n), delta_t=1 / sample_rate), TimeSeries(np.zeros(n), delta_t=1 / sample_rate)
    ta.data[: len(a)] = a
    tb.data[: len(b)] = b
    psd = aLIGOZeroDetHighPower(n // 2 + 1, sample_rate / n, f_lower - 1.0)
    return float(match(ta, tb, psd=psd, low_frequency_cutoff=f_lower)[0])


def fitfactor_hplus(exe, approximant, m1, m2, e0, f_ecc, f_lower, sample_rate):
    """h+ of `fitfactor waveform` (face on, 1 Mpc), e0 at f_ecc, from f_lower."""
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "h.txt")
        subprocess.run([exe, "waveform", "--approximant", approximant, "--mass1", str(m1), "--mass2", str(m2),
                        "--eccentricity", str(e0), "--f-ecc", str(f_ecc), "--f-lower", str(f_lower),
                        "--sample-rate", str(sample_rate), "--quiet", "--out", out], check=True)
        return np.loadtxt(out)[:, 1]
