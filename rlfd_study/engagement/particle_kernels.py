"""Compiled inner loops of one particle-filter step (Algorithm 1), for :mod:`.attention`.

Two stretches of the step cost numpy a dozen full passes over the (3, P, M) cloud, or a
serial loop per element (running sums, ``np.repeat``, ``np.take``): forming the prediction
errors x_t - J_t with their squared lengths, and systematic resampling. Here each is a few
tight loops over a filter's row, compiled by numba. The transcendental functions (log,
cos, sin, exp) stay in numpy, whose SIMD loops are faster than scalar calls.

Both loops do the numpy reference's float32 operations in the same order (no fast-math,
so no reordering or fused multiply-add), which makes the new cloud bit-for-bit the one
:meth:`~rlfd_study.engagement.attention.ParticleFilterBank.step` computes with
``kernel="numpy"``; tests/test_attention.py checks it. The cloud sizes (Eq. 4) are summed
by the same numpy code for both.
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np

_JIT: dict[str, Any] = {"cache": True, "nogil": True, "boundscheck": False, "error_model": "numpy"}


@numba.njit(**_JIT)
def errors_from_pairs(ln_u, cos_t, sin_t, neg2var, e, shift, err, d2, log_w):  # pragma: no cover - compiled
    """Prediction errors for an even M from Box-Muller pieces, fused.

    ``ln_u``, ``cos_t``, ``sin_t``: (3 P, M / 2) float32, row ``k P + j`` for coordinate k of
    joint j; ``neg2var``: (P,) -2 sigma_j (the variance, so ``sqrt(ln u * neg2var)`` is the
    scaled radius); ``e``: (3, P, M) particles as offsets from the last observation;
    ``shift``: (3, P) Delta_(t-1) - (J_t - J_(t-1)). Writes ``err`` = x_t - J_t (3, P, M),
    ``d2`` = |err|^2 (P, M) and ``log_w`` = -2 (d2 - min_row d2) (P, M), the log of the
    Eq. 3 weight up to the normaliser.

    Nine flat array arguments on purpose: each is a buffer the filter bank allocates once
    and reuses every frame, in its own float32 layout, and numba compiles (and caches, with
    ``cache=True``) a function of plain arrays; a jitclass or record to group them cannot
    be cached and would hide the layouts the loops rely on.
    """
    _, p, m = e.shape
    h = m // 2
    for k in range(3):  # one simple loop per row: the compiler vectorises it
        for j in range(p):
            row = k * p + j
            s = shift[k, j]
            v = neg2var[j]
            for i in range(h):
                r = np.sqrt(ln_u[row, i] * v)
                err[k, j, i] = cos_t[row, i] * r + e[k, j, i] + s
                err[k, j, h + i] = sin_t[row, i] * r + e[k, j, h + i] + s
    _squared_norms_and_log_weights(err, d2, log_w)


@numba.njit(**_JIT)
def errors_from_noise(noise, e, shift, err, d2, log_w):  # pragma: no cover - compiled
    """Prediction errors from ready-made noise (3, P, M) (any M); outputs as
    :func:`errors_from_pairs`."""
    _, p, m = e.shape
    for k in range(3):
        for j in range(p):
            s = shift[k, j]
            for i in range(m):
                err[k, j, i] = noise[k, j, i] + e[k, j, i] + s
    _squared_norms_and_log_weights(err, d2, log_w)


@numba.njit(**_JIT)
def _squared_norms_and_log_weights(err, d2, log_w):  # pragma: no cover - compiled
    """d2 = |err|^2 over the three coordinates (P, M), then each filter's log weights."""
    _, p, m = err.shape
    for j in range(p):
        for i in range(m):
            a0, a1, a2 = err[0, j, i], err[1, j, i], err[2, j, i]
            d2[j, i] = a0 * a0 + a1 * a1 + a2 * a2
        _log_weights(d2[j], _min(d2[j]), log_w[j])


@numba.njit(**_JIT)
def _min(x):  # pragma: no cover - compiled
    """min of a float32 row with eight running minima side by side: one would wait on each
    compare, and the order does not matter (a minimum does not round)."""
    n = x.shape[0]
    a = b = c = d = e = f = g = h = np.float32(np.inf)
    n8 = n - n % 8
    for i in range(0, n8, 8):
        a, b, c, d = min(a, x[i]), min(b, x[i + 1]), min(c, x[i + 2]), min(d, x[i + 3])
        e, f, g, h = min(e, x[i + 4]), min(f, x[i + 5]), min(g, x[i + 6]), min(h, x[i + 7])
    for i in range(n8, n):
        a = min(a, x[i])
    return min(min(min(a, b), min(c, d)), min(min(e, f), min(g, h)))


@numba.njit(**_JIT)
def _log_weights(d2, lo, log_w):  # pragma: no cover - compiled
    """One filter's -2 (d2 - lo): the log of its Eq. 3 weights, scaled so the largest is 1."""
    for i in range(d2.shape[0]):
        log_w[i] = (d2[i] - lo) * np.float32(-2.0)


@numba.njit(**_JIT)
def systematic_resample(w, u, err, out, counts, last):  # pragma: no cover - compiled
    """Systematic resampling of every filter.

    ``w``: (P, M) unnormalised weights (overwritten by their running sums); ``u``: (P,)
    float32 uniforms in [0, 1), one pointer offset per filter; ``err``: (3, P, M) the
    predicted cloud; ``last``: (M + 1,) int32 scratch. Writes the resampled cloud to ``out``
    and the copies of each particle to ``counts`` (P, M).

    Pointers sit at (1 - u) + k - 1, k = 1..M, on the running sum scaled to [0, M] and
    shifted by j M: particle i is copied trunc(min(cdf_i + 1 - u, (j + 1) M)) minus the
    same of particle i - 1 times, the last particle of a filter closing it at exactly M.

    No branch depends on the data (it would mispredict on every uneven count): particle i
    marks the slot ``upto_i`` where the copies of later particles start (``last[upto_i]
    = i + 1``, the last writer being the largest such i), and a running maximum of the
    marks gives every slot its source particle, copied by a gather.
    """
    _, p, m = err.shape
    mf = np.float32(m)
    for j in range(p):
        scale = mf / _running_sum(w[j])
        offset = np.float32(j * m) + (np.float32(1.0) - u[j])
        end = np.float32(j * m + m)
        base = j * m
        # pointers up to each particle (a loop the compiler vectorises); the clamp also
        # turns a NaN (from non-finite weights) into a valid slot, not a wild index
        for i in range(m - 1):
            x = w[j, i] * scale + offset
            x = x if x < end else end
            counts[j, i] = np.int32(x) - base
        counts[j, m - 1] = m
        last[:] = 0
        before = 0
        for i in range(m):  # copies: difference of pointer counts; mark where later ones start
            upto = counts[j, i]
            counts[j, i] = upto - before
            before = upto
            last[upto] = i + 1
        src = 0
        for k in range(m):
            src = max(src, last[k])
            out[0, j, k] = err[0, j, src]
            out[1, j, k] = err[1, j, src]
            out[2, j, k] = err[2, j, src]


@numba.njit(**_JIT)
def _running_sum(w):  # pragma: no cover - compiled
    """In-place running sum of one filter's float32 weights, in order (the reference's
    ``np.cumsum``); returns the total."""
    acc = np.float32(0.0)
    for i in range(w.shape[0]):
        acc += w[i]
        w[i] = acc
    return acc
