# SPDX-License-Identifier: GPL-3.0-or-later
"""The overlap the study scripts share: two time series (same sample rate, starting at sample 0),
zero-padded to a power of two with 2 s to spare, aLIGO ZDHP, maximised over t_c and phi_c by
pycbc.filter.match."""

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
