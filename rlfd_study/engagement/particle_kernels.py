"""Compiled inner loops of one particle-filter step (Algorithm 1), for :mod:`.attention`.

Two stretches of the step cost numpy a dozen full passes over the (3, P, M) cloud, or a
serial loop per element (running sums, ``np.repeat``, ``np.take``): forming the prediction
errors x_t - J_t with their squared lengths, and systematic resampling. Here each is one
pass, compiled by numba. The transcendental functions (log, cos, sin, exp) stay in numpy,
whose SIMD loops are faster than scalar calls.

Both loops do the numpy reference's float32 operations in the same order (no fast-math,
so no reordering or fused multiply-add), which makes the new cloud bit-for-bit the one
:meth:`~rlfd_study.engagement.attention.ParticleFilterBank.step` computes with
``kernel="numpy"``; tests/test_attention.py checks it. Only the cloud-size sums differ in
the last digits: they are accumulated in float64 in particle order here.
"""
from __future__ import annotations

import numba
import numpy as np

_JIT = {"cache": True, "nogil": True, "boundscheck": False, "error_model": "numpy"}


@numba.njit(**_JIT)
def errors_from_pairs(ln_u, cos_t, sin_t, neg2var, e, shift, err, d2, log_w):  # pragma: no cover - compiled
    """Prediction errors for an even M from Box-Muller pieces, fused.

    ``ln_u``, ``cos_t``, ``sin_t``: (3 P, M / 2) float32, row ``k P + j`` for coordinate k of
    joint j; ``neg2var``: (P,) -2 sigma_j (the variance, so ``sqrt(ln u * neg2var)`` is the
    scaled radius); ``e``: (3, P, M) particles as offsets from the last observation;
    ``shift``: (3, P) Delta_(t-1) - (J_t - J_(t-1)). Writes ``err`` = x_t - J_t (3, P, M),
    ``d2`` = |err|^2 (P, M) and ``log_w`` = -2 (d2 - min_row d2) (P, M), the log of the
    Eq. 3 weight up to the normaliser.
    """
    _, p, m = e.shape
    h = m // 2
    for j in range(p):
        s0, s1, s2 = shift[0, j], shift[1, j], shift[2, j]
        v = neg2var[j]
        r0, r1, r2 = j, p + j, 2 * p + j  # rows of the three coordinates
        lo = np.float32(np.inf)
        for i in range(h):
            q0 = np.sqrt(ln_u[r0, i] * v)
            q1 = np.sqrt(ln_u[r1, i] * v)
            q2 = np.sqrt(ln_u[r2, i] * v)
            a0 = cos_t[r0, i] * q0 + e[0, j, i] + s0
            a1 = cos_t[r1, i] * q1 + e[1, j, i] + s1
            a2 = cos_t[r2, i] * q2 + e[2, j, i] + s2
            b0 = sin_t[r0, i] * q0 + e[0, j, h + i] + s0
            b1 = sin_t[r1, i] * q1 + e[1, j, h + i] + s1
            b2 = sin_t[r2, i] * q2 + e[2, j, h + i] + s2
            err[0, j, i], err[1, j, i], err[2, j, i] = a0, a1, a2
            err[0, j, h + i], err[1, j, h + i], err[2, j, h + i] = b0, b1, b2
            da = a0 * a0 + a1 * a1 + a2 * a2
            db = b0 * b0 + b1 * b1 + b2 * b2
            d2[j, i] = da
            d2[j, h + i] = db
            lo = min(lo, da, db)
        _log_weights(d2[j], lo, log_w[j])


@numba.njit(**_JIT)
def errors_from_noise(noise, e, shift, err, d2, log_w):  # pragma: no cover - compiled
    """Prediction errors from ready-made noise (3, P, M) (any M); outputs as
    :func:`errors_from_pairs`."""
    _, p, m = e.shape
    d2[:, :] = np.float32(0.0)
    for k in range(3):
        for j in range(p):
            s = shift[k, j]
            for i in range(m):
                a = noise[k, j, i] + e[k, j, i] + s
                err[k, j, i] = a
                d2[j, i] += a * a
    for j in range(p):
        _log_weights(d2[j], d2[j].min(), log_w[j])


@numba.njit(**_JIT)
def _log_weights(d2, lo, log_w):  # pragma: no cover - compiled
    """One filter's -2 (d2 - lo): the log of its Eq. 3 weights, shifted so the largest is 1."""
    for i in range(d2.shape[0]):
        log_w[i] = (d2[i] - lo) * np.float32(-2.0)


@numba.njit(**_JIT)
def systematic_resample(w, u, err, d2, out, counts, sums, last):  # pragma: no cover - compiled
    """Systematic resampling of every filter, and the two cloud-size sums.

    ``w``: (P, M) unnormalised weights (overwritten by their running sums); ``u``: (P,)
    float32 uniforms in [0, 1), one pointer offset per filter; ``err``: (3, P, M) the
    predicted cloud; ``d2``: (P, M) its squared errors; ``last``: (P, M + 1) int32 zeros
    (scratch, left zeroed). Writes the resampled cloud to ``out``, the copies of each
    particle to ``counts`` (P, M) and, per filter, ``sums[0, j]`` = sum of d2 over the
    predicted cloud and ``sums[1, j]`` = the same over the resampled one (sum counts x d2).

    Pointers sit at (1 - u) + k - 1, k = 1..M, on the running sum scaled to [0, M] and
    shifted by j M: particle i is copied trunc(min(cdf_i + 1 - u, (j + 1) M)) minus the
    same of particle i - 1 times, the last particle of a filter closing it at exactly M.

    No branch depends on the data (it would mispredict on every uneven count): particle i
    marks the slot ``upto_i`` where the copies of later particles start (``last[j, upto_i]
    = i + 1``, the last writer being the largest such i), and a running maximum of the
    marks gives every slot its source particle, copied by a gather.
    """
    _, p, m = err.shape
    mf = np.float32(m)
    for j in range(p):
        acc = np.float32(0.0)
        pred = 0.0
        for i in range(m):
            acc += w[j, i]
            w[j, i] = acc
            pred += d2[j, i]
        scale = mf / acc
        offset = np.float32(j * m) + (np.float32(1.0) - u[j])
        end = np.float32(j * m + m)
        base = j * m
        before = 0
        for i in range(m - 1):
            x = w[j, i] * scale + offset
            if not x < end:  # the clamp; also turns a NaN (from non-finite weights) into a
                x = end  # valid slot instead of an out-of-range index
            upto = np.int32(x) - base  # pointers up to particle i
            counts[j, i] = upto - before
            before = upto
            last[j, upto] = i + 1
        counts[j, m - 1] = m - before
        src = 0
        kept = 0.0
        for k in range(m):
            src = max(src, last[j, k])
            last[j, k] = 0
            out[0, j, k] = err[0, j, src]
            out[1, j, k] = err[1, j, src]
            out[2, j, k] = err[2, j, src]
            kept += d2[j, src]
        last[j, m] = 0
        sums[0, j] = pred
        sums[1, j] = kept
