"""Instant attention (paper Section 3.2, Algorithm 1, Eq. 2-4): one particle filter per
tracked joint; the joint whose cloud is largest (least predictable) gets the attention.

All filters advance together as ``(3, P, M)`` arrays (P joints, M particles); the only
Python loop is over frames. Per frame ``t``, for every tracked joint:

1. prediction (Eq. 2): ``x_t = x_{t-1} + Delta_{t-1} + N(0, sigma I)`` with
   ``Delta_{t-1} = J_{t-1} - J_{t-2}`` (zero on the first two frames);
2. importance weight (Eq. 3): ``w = eta * exp(-2 |x_t - J_t|^2)``;
3. resampling in proportion to ``w``: **systematic** resampling (one uniform offset per
   joint, M evenly spaced pointers; lower variance than multinomial and O(M));
4. cloud size (Eq. 4): ``sigma_t = alpha / M * sum_m |x_t - J_t|^2``;
5. attention: the joint with the largest ``sigma_t``.

Choices the paper leaves open (all configurable, defaults justified):

* **Length unit** (``length_unit``, default ``"cm"``). Eq. 3 and 4 have fixed constants
  (the 2 in the exponent, alpha = 0.02, sigma starting at 1), so the unit decides what
  counts as "unexpected": the filter separates predictable from unpredictable motion only
  when an unexpected per-frame deviation is of order one unit. At 30 fps a limb that
  starts to swing deviates by a few centimetres per frame: in centimetres it wins the
  attention at once; in metres the likelihood is flat (exp(-2 * 0.03^2) ~ 1) and every
  cloud behaves the same. Positions come in metres and are scaled by the unit internally;
  ``sigma`` is reported in the filter unit squared.
* **sigma as a variance** (``noise="variance"``, default): the paper writes the noise
  covariance as ``sigma I``, so the per-axis standard deviation is ``sqrt(sigma)``;
  ``noise="std"`` uses sigma itself as the standard deviation.
* **When sigma is measured** (``measure="resampled"``, default): Algorithm 1 updates sigma
  (line 14) after drawing the new particles (lines 12-13), so it is the spread of the
  resampled cloud around the observation; ``measure="predicted"`` uses the cloud before
  resampling (the raw prediction error).
* **Independent draws** (``draws``, default 16, with ``particles`` 125): the paper does not
  fix M, and one filter's sigma is one Monte-Carlo draw of the cloud size: the largest
  cloud then depends on the seed (two seeds often disagree on the argmax).
  ``draws`` K runs K independent filters per joint (one bank of K x P filters, every draw
  from the one seeded generator) and reports ``sigma`` as the geometric mean of the K
  (log sigma averaged), the filter's expected cloud size estimated K times more precisely.
  At the same particle budget per joint, K filters of M/K particles beat one of M
  (``benchmarks/bench_gaze.py``'s trade-off table, in the README). ``draws: 1`` is
  Algorithm 1's one filter per joint, bit for bit as before.
* **Start**: every cloud starts as M copies of the joint's first observed position with
  ``sigma = sigma_init``; frame 0 already runs one filter step (with Delta = 0), so every
  frame has an attended joint. Ties go to the first tracked joint.

Gaussian noise is drawn by Box-Muller straight from the seeded generator's raw 64-bit
output (each word gives two 23-bit uniforms; exact normal samples up to that resolution,
about three times cheaper than numpy's float32 ziggurat for these array sizes), then scaled
per joint. Internally particles are float32 offsets from the last observation (see
:class:`ParticleFilterBank`); the arithmetic is that of Eq. 2-4. The prediction errors and
the resampling run in compiled loops (:mod:`.particle_kernels`, numba) that reproduce the
plain-numpy reference here bit for bit; the cost per frame is measured by
``benchmarks/bench_engagement.py``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rlfd_study.engagement.settings import DEFAULT_FILTER, UNIT_SCALE, FilterSettings
from rlfd_study.errors import InputError

_TINY_SIGMA = 1e-30  # log floor when draws are averaged: a cloud of size 0 is the smallest, not -inf
MAX_POSITION_M = 1e4  # a tracked joint 10 km away is a unit mistake, not a motion


@dataclass(frozen=True)
class AttentionTrace:
    """What Instant attention decided, frame by frame.

    ``joint``: (T,) index into ``names`` of the attended joint; ``point``: (T, 3) its world
    position (metres); ``sigma``: (T, P) cloud sizes (filter unit squared); ``switches``:
    how many times the attended joint changed; ``particles``: (T, P, M, 3) world metres
    (float32) when asked for (debug overlay), else ``None``.
    """

    names: tuple[str, ...]
    joint: np.ndarray
    point: np.ndarray
    sigma: np.ndarray
    switches: int
    length_unit: str
    particles: np.ndarray | None = None

    @property
    def joint_names(self) -> list[str]:
        return [self.names[i] for i in self.joint]

    def share(self) -> dict[str, float]:
        """Fraction of frames each joint held the attention."""
        counts = np.bincount(self.joint, minlength=len(self.names)) / max(len(self.joint), 1)
        return {n: float(c) for n, c in zip(self.names, counts)}


_ONE_BITS = np.uint32(0x3F800000)  # float32 1.0: OR-ed with 23 random mantissa bits gives [1, 2)
_TWO_PI = np.float32(2.0 * np.pi)


def _log_uniform_and_angle(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The two halves of ``n`` Box-Muller pairs, float32 (n,) each: ln u with u in (0, 1],
    and the angle 2 pi f.

    One raw 64-bit draw per pair, its two 32-bit halves made into floats f in [1, 2) by
    keeping 23 bits as the mantissa; u = 2 - f (so the log is finite); cos and sin have
    period 2 pi, so the angle's offset of 2 pi does not matter. Both are views of one buffer."""
    bits = rng.bit_generator.random_raw(n).view(np.uint32)  # 2n words
    bits >>= np.uint32(9)
    bits |= _ONE_BITS
    f = bits.view(np.float32)
    ln_u, phi = f[:n], f[n:]
    np.subtract(np.float32(2.0), ln_u, out=ln_u)
    np.log(ln_u, out=ln_u)
    phi *= _TWO_PI
    return ln_u, phi


def _scaled_normal(
    rng: np.random.Generator, spread: np.ndarray, m: int, out: np.ndarray | None = None
) -> np.ndarray:
    """(3, P, M) float32 normal noise with per-joint standard deviation ``spread`` (P,).

    Box-Muller on the whole block at once (:func:`_log_uniform_and_angle`): radius
    sqrt(-2 ln u), samples radius x cos and radius x sin. With M even, a pair's two samples
    lie in the same row (cosines in the first half of each (coordinate, joint) row, sines
    in the second), so the joint's spread scales the radius once per pair instead of every
    sample; with M odd, cosines fill the first half of the flat block, sines the second.
    Every op is in place."""
    p = spread.shape[0]
    size = 3 * p * m
    n = (size + 1) // 2
    r, phi = _log_uniform_and_angle(rng, n)
    z = out if out is not None else np.empty((3, p, m), dtype=np.float32)
    spread = np.asarray(spread, dtype=np.float32)
    if m % 2 == 0:  # radius x spread = sqrt(ln u x (-2 spread^2)): one pass less
        h = m // 2
        rows = z.reshape(3 * p, m)
        r = r.reshape(3, p, h)
        r *= (np.float32(-2.0) * np.square(spread))[:, None]
        r = np.sqrt(r, out=r).reshape(3 * p, h)
        phi = phi.reshape(3 * p, h)
        np.cos(phi, out=rows[:, :h])
        rows[:, :h] *= r
        np.sin(phi, out=rows[:, h:])
        rows[:, h:] *= r
        return z
    r *= np.float32(-2.0)
    np.sqrt(r, out=r)
    flat = z.reshape(-1)
    np.cos(phi, out=flat[:n])
    flat[:n] *= r
    np.sin(phi[: size - n], out=flat[n:])
    flat[n:] *= r[: size - n]
    z *= spread[:, None]
    return z


class ParticleFilterBank:
    """P particle filters of M particles each, advanced together (Algorithm 1).

    Positions given to :meth:`step` are in metres; internally everything is in the filter
    length unit (``settings.length_unit``). ``sigma`` holds the current cloud sizes (P,).

    ``settings.kernel`` ``"numba"`` (default) forms the prediction errors and resamples in
    compiled loops (:mod:`.particle_kernels`); ``"numpy"`` is the plain-numpy reading of the
    same steps, kept as the reference the compiled loops are tested against. Both give the
    same clouds and cloud sizes bit for bit, so the same trace.
    """

    def __init__(
        self,
        first: np.ndarray,
        settings: FilterSettings = DEFAULT_FILTER,
        seed: int | np.random.Generator = 0,
    ) -> None:
        settings.check()
        first = np.asarray(first, dtype=float)
        if first.ndim != 2 or first.shape[1] != 3 or first.shape[0] == 0:
            raise InputError(f"expected (P, 3) joint positions, got shape {first.shape}", field="positions")
        self.scale = UNIT_SCALE[settings.length_unit]
        self.m = int(settings.particles)
        self.alpha = float(settings.alpha)
        self.noise = settings.noise
        self.measure = settings.measure
        self.kernel = settings.kernel
        self.rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        obs = np.ascontiguousarray(first.T * self.scale, dtype=np.float32)  # (3, P): coordinates first, so
        p = obs.shape[1]  # the particle axis is the long contiguous one
        # Particles are stored as offsets from the last observation, e = x - J_(t-1), so
        # Eq. 2 becomes  x_t - J_t = e + (Delta_(t-1) - (J_t - J_(t-1))) + noise: the same
        # arithmetic with one per-joint shift instead of two full passes (and small numbers
        # in float32). :meth:`particles_world` adds the observation back.
        self.e = np.zeros((3, p, self.m), dtype=np.float32)
        self.sigma = np.full(p, float(settings.sigma_init))
        self._prev = obs  # J_(t-1)
        self._delta = np.zeros_like(obs)  # Delta_(t-1) = J_(t-1) - J_(t-2); zero at the start
        self._allocate_scratch(p)

    def _allocate_scratch(self, p: int) -> None:
        """Buffers reused every frame: a step allocates no big arrays but the raw random bits
        (and, with the numpy kernel, the resampling index)."""
        self._err = np.empty_like(self.e)
        self._sq = np.empty_like(self.e)  # squares (numpy) or odd-M noise (numba)
        self._spare = np.empty_like(self.e)  # the next resampled cloud (swapped with e)
        self._d2 = np.empty((p, self.m), dtype=np.float32)
        self._counts = np.empty((p, self.m), dtype=np.int32)  # copies of each particle
        if self.kernel == "numba":
            from rlfd_study.engagement import particle_kernels

            self._kernels = particle_kernels
            self._w = np.empty((p, self.m), dtype=np.float32)
            self._cos = np.empty(3 * p * (self.m // 2), dtype=np.float32)
            self._last = np.empty(self.m + 1, dtype=np.int32)
        else:
            self._flat = np.arange(p * self.m, dtype=np.int32)
            self._below = np.empty((p, self.m), dtype=np.int32)
            self._row_start = (np.arange(p, dtype=np.float32) * self.m)[:, None]  # j M, (P, 1)
            self._row_end = self._row_start + np.float32(self.m)

    def step(self, observed: np.ndarray) -> np.ndarray:
        """Advance every filter with this frame's joint positions (P, 3) metres; returns sigma (P,)."""
        obs = np.ascontiguousarray(
            np.asarray(observed, dtype=float).T * self.scale, dtype=np.float32
        )  # J_t, (3, P)
        step = obs - self._prev  # J_t - J_(t-1)
        spread = np.sqrt(self.sigma) if self.noise == "variance" else self.sigma
        shift = self._delta - step  # x_t - J_t = e + noise + shift, x_t from Eq. 2
        if self.kernel == "numba":
            self._step_compiled(spread, shift)
        else:
            self._step_numpy(spread, shift)
        self.sigma = self._cloud_size()
        self._delta, self._prev = step, obs
        return self.sigma

    def _cloud_size(self) -> np.ndarray:
        """Eq. 4, sigma = alpha / M sum_m |x_m - J_t|^2 (P,): over the resampled cloud (each
        predicted particle's error times its copies) or over the predicted one."""
        if self.measure == "resampled":
            total = np.einsum("pm,pm->p", self._counts.astype(np.float32), self._d2)
        else:
            total = np.einsum("pm->p", self._d2)
        return self.alpha / self.m * total.astype(np.float64)

    def _step_compiled(self, spread: np.ndarray, shift: np.ndarray) -> None:
        """Prediction, weights and resampling (the new cloud, the copies in ``_counts``, the
        squared errors in ``_d2``) with the compiled loops."""
        k = self._kernels
        _, p, m = self.e.shape
        err, d2, w = self._err, self._d2, self._w
        if m % 2 == 0:
            ln_u, phi = _log_uniform_and_angle(self.rng, 3 * p * (m // 2))
            cos_t = np.cos(phi, out=self._cos)
            sin_t = np.sin(phi, out=phi)
            neg2var = np.float32(-2.0) * np.square(np.asarray(spread, dtype=np.float32))
            rows = (3 * p, m // 2)
            k.errors_from_pairs(
                ln_u.reshape(rows),
                cos_t.reshape(rows),
                sin_t.reshape(rows),
                neg2var,
                self.e,
                shift,
                err,
                d2,
                w,
            )
        else:
            noise = _scaled_normal(self.rng, np.asarray(spread, dtype=np.float32), m, out=self._sq)
            k.errors_from_noise(noise, self.e, shift, err, d2, w)
        np.exp(w, out=w)  # Eq. 3 up to eta
        u = self.rng.random(p, dtype=np.float32)
        k.systematic_resample(w, u, err, self._spare, self._counts, self._last)
        self._spare, self.e = self.e, self._spare

    def _step_numpy(self, spread: np.ndarray, shift: np.ndarray) -> None:
        """The same step in plain numpy (the reference)."""
        _, p, m = self.e.shape
        err = _scaled_normal(self.rng, spread, m, out=self._err)  # N(0, sigma I)
        err += self.e
        err += shift[:, :, None]  # x_t - J_t
        sq = np.square(err, out=self._sq)
        d2 = np.add(sq[0], sq[1], out=self._d2)
        d2 += sq[2]  # |x_t - J_t|^2, (P, M)
        # Eq. 3 (eta is the normaliser; shifting by the minimum keeps exp finite).
        w = np.subtract(d2, d2.min(axis=1, keepdims=True), out=sq[1])
        w *= np.float32(-2.0)
        np.exp(w, out=w)
        cdf = np.cumsum(w, axis=1, out=w)
        cdf *= m / cdf[:, -1:]  # scaled to [0, M]
        # Systematic resampling: pointers u0 + k, k = 0..M-1 on that scale; particle i is
        # copied (#pointers <= cdf_i) - (#pointers <= cdf_(i-1)) times.
        # floor(cdf - u0) + 1 = trunc(cdf + 1 - u0), the argument being positive. Row j is
        # shifted by j M so that the counts are one flat difference over all filters (in
        # float32 that moves each pointer by under 0.005 of a spacing for P M < 32768, less
        # than the float32 running sum's own rounding).
        # The clamp catches a cdf rounded above M (else a count could come out negative).
        cdf += self._row_start + (np.float32(1.0) - self.rng.random((p, 1), dtype=np.float32))
        np.fmin(cdf, self._row_end, out=cdf)  # fmin: a NaN weight also becomes the row end
        below = self._below.reshape(-1)  # pointers at or before each particle, all filters
        np.copyto(below, cdf.reshape(-1), casting="unsafe")  # trunc
        below[m - 1 :: m] = self._row_end.ravel()
        counts = self._counts.reshape(-1)
        counts[0] = below[0]
        np.subtract(below[1:], below[:-1], out=counts[1:])
        idx = np.repeat(self._flat, counts)
        nxt = self._spare
        np.take(err.reshape(3, p * m), idx, axis=1, out=nxt.reshape(3, p * m), mode="clip")  # unbuffered
        self._spare, self.e = self.e, nxt

    def particles_world(self) -> np.ndarray:
        """Current particles (P, M, 3) in metres."""
        return np.moveaxis(self.e + self._prev[:, :, None], 0, -1) / np.float32(self.scale)


def _checked_positions(positions: np.ndarray, names: list[str] | tuple[str, ...]) -> np.ndarray:
    """``positions`` as float (T, P, 3), finite, in metres (InputError otherwise)."""
    positions = np.asarray(positions, dtype=float)
    if positions.ndim != 3 or positions.shape[2] != 3 or positions.shape[1] != len(names):
        raise InputError(f"expected positions (T, {len(names)}, 3), got {positions.shape}", field="positions")
    if positions.shape[0] == 0 or positions.shape[1] == 0:
        raise InputError("attention needs at least one frame and one tracked joint", field="tracked")
    if not np.all(np.isfinite(positions)):
        raise InputError("joint positions contain NaN or infinite values", field="positions")
    if np.abs(positions).max() > MAX_POSITION_M:  # in the filter's float32 cm they would overflow
        raise InputError(
            f"joint positions lie over {MAX_POSITION_M:g} m from the origin: expected metres",
            field="positions",
        )
    return positions


def instant_attention(
    positions: np.ndarray,
    names: list[str] | tuple[str, ...],
    settings: FilterSettings = DEFAULT_FILTER,
    *,
    seed: int = 0,
    keep_particles: bool = False,
) -> AttentionTrace:
    """Run Algorithm 1 over a clip: ``positions`` (T, P, 3) world metres of the tracked
    joints ``names``; returns the attended joint, its position and every cloud size per frame.

    With ``settings.draws`` K > 1 every joint has K independent filters (one bank of K x P:
    the positions repeated K times) and ``sigma`` is their geometric mean; the kept
    particles are those of the first draw."""
    positions = _checked_positions(positions, names)
    t_count, p, _ = positions.shape
    k = int(settings.draws)
    observed = np.tile(positions, (1, k, 1)) if k > 1 else positions
    bank = ParticleFilterBank(observed[0], settings, seed)
    sigma = np.empty((t_count, p * k))
    kept = np.empty((t_count, p, settings.particles, 3), dtype=np.float32) if keep_particles else None
    for t in range(t_count):
        sigma[t] = bank.step(observed[t])
        if kept is not None:
            kept[t] = bank.particles_world()[:p]
    if k > 1:
        sigma = np.exp(np.log(np.maximum(sigma, _TINY_SIGMA)).reshape(t_count, k, p).mean(axis=1))
    joint = np.argmax(sigma, axis=1)
    point = positions[np.arange(t_count), joint]
    switches = int(np.count_nonzero(joint[1:] != joint[:-1]))
    return AttentionTrace(tuple(names), joint, point, sigma, switches, settings.length_unit, kept)
