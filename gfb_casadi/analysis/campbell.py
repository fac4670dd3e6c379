"""Campbell diagram with modes followed by their shapes (thesis 3.1).

Each column of the result is one physical mode: the modes found at the first speed, in
order of damped frequency, followed from speed to speed by eigenvector continuity.

- Matching: the modes at the next speed are matched to the followed ones by the modal
  assurance criterion ``MAC(a, b) = |a^H b|^2 / (|a|^2 |b|^2)`` of their full-model
  shapes, one to one (``scipy.optimize.linear_sum_assignment`` on the MAC matrix), among
  twice as many candidate modes as are followed, so that a mode is found when its
  frequency rank changes.
- Refinement: where a match is ambiguous (best MAC below ``MAC_CLEAR``, or its distance
  ``1 - MAC`` not at least 4 times (``1 / GAP_RATIO``) smaller than the next candidate's)
  the speed step is halved and the modes followed
  through the midpoint, up to ``MAX_HALVINGS`` times. Modes of distinct shapes that cross
  in frequency (a forward and a backward mode) are told apart by their shapes and cross;
  a veering (two modes exchanging their shapes over a speed interval) is resolved into
  small steps over which the shapes change little, so the followed modes veer. A mode
  that finds no match above ``MAC_LOST`` (it became overdamped, or left the candidates)
  is NaN from there on.
- Critical speeds: where a followed forward or planar mode's damped frequency minus the
  speed changes sign between two speeds, Brent's method on ``omega_j(Omega) - Omega``,
  with the mode identified at each trial speed by MAC against its shape at the bracket.
- Threshold speed: the same root finding on the log decrement of the followed mode that
  turns unstable first.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy.optimize import brentq, linear_sum_assignment

from gfb_casadi.analysis import modal

MAC_CLEAR = 0.9        # a match at least this good ...
GAP_RATIO = 0.25       # ... and with 1 - MAC at most this fraction of the next
                       # candidate's 1 - MAC is unambiguous
MAC_LOST = 0.5         # below this after refinement: the mode is lost
MAX_HALVINGS = 8       # of one speed step (1/256 of it at most)


@dataclass(frozen=True)
class CampbellResult:
    """Followed modes over speed. speeds (n_speed,) rad/s; damped_frequency,
    log_decrement, damping_ratio, forward_fraction (n_speed, n_mode), NaN where a mode
    is lost; eigenvalues (n_speed, n_mode) complex 1/s; whirl (n_speed, n_mode) int8
    (+1 forward, -1 backward, 0 planar or lost); mac (n_speed, n_mode): the worst MAC
    of the matches from the previous speed (1 at the first, NaN when lost);
    critical_speeds (n_crit,) rad/s ascending and critical_modes (n_crit,) the column
    of each; threshold_speed rad/s (NaN: stable over the range, or unstable from the
    start, see unstable_from_start); shapes (n_speed, ndof_full, n_mode) complex.
    """
    speeds: np.ndarray
    eigenvalues: np.ndarray
    damped_frequency: np.ndarray
    log_decrement: np.ndarray
    damping_ratio: np.ndarray
    forward_fraction: np.ndarray
    whirl: np.ndarray
    mac: np.ndarray
    critical_speeds: np.ndarray
    critical_modes: np.ndarray
    threshold_speed: float
    unstable_from_start: bool
    shapes: np.ndarray


def mac(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """MAC matrix (n_a, n_b) of shapes a (ndof, n_a) and b (ndof, n_b), in [0, 1]."""
    num = np.abs(a.conj().T @ b) ** 2
    den = np.outer(np.sum(np.abs(a) ** 2, axis=0), np.sum(np.abs(b) ** 2, axis=0))
    return num / np.maximum(den, np.finfo(float).tiny)


class _Modes:
    """The candidate modes at one speed: eigenvalues lam (n,), shapes (ndof, n),
    forward fractions ff (n,) and whirl (n,) str, from modal.eigen."""

    def __init__(self, model, bearings, speed, n_candidates, whirl="synchronous"):
        self.speed = float(speed)
        r = modal.eigen(model, bearings, self.speed, n_candidates, whirl)
        self.lam, self.shapes = r.eigenvalues, r.shapes
        self.ff, self.whirl = r.forward_fraction, r.whirl

    def align(self, followed: np.ndarray) -> None:
        """Within each group of (numerically) equal eigenvalues, where any combination
        of the shapes is a mode (a crossing met exactly on a grid speed), take the
        projections of the followed shapes (ndof, n_follow) that lie most in the
        group's span as its shapes, so the match continues the followed modes."""
        lam, n = self.lam, len(self.lam)
        j = 0
        while j < n:
            k = j + 1
            while k < n and abs(lam[k] - lam[j]) <= modal.PAIR_TOL * abs(lam[j]):
                k += 1
            if k - j > 1 and followed.shape[1]:
                q, _ = np.linalg.qr(self.shapes[:, j:k])
                c = q.conj().T @ followed                    # (group, n_follow)
                inside = np.argsort(-np.linalg.norm(c, axis=0), kind="stable")[:k - j]
                shapes = modal.normalise_shapes(q @ c[:, np.sort(inside)])
                if np.linalg.matrix_rank(shapes, tol=1e-8) == k - j:
                    self.shapes = self.shapes.copy()
                    self.shapes[:, j:k] = shapes
                    self.ff = self.ff.copy()
                    self.ff[j:k] = modal.whirl_fraction(shapes)
                    self.whirl = modal.whirl_of(self.ff)
            j = k


def _match(shapes: np.ndarray, b: _Modes):
    """(index into b per followed shape, -1 if lost; MAC of each; ambiguous?)"""
    b.align(shapes)
    m = mac(shapes, b.shapes)
    n_follow, n_cand = m.shape
    index = np.full(n_follow, -1)
    best = np.zeros(n_follow)
    if n_cand:
        rows, cols = linear_sum_assignment(-m)
        index[rows], best[rows] = cols, m[rows, cols]
    ambiguous = False
    for j in range(n_follow):
        others = np.delete(m[j], index[j]) if index[j] >= 0 else m[j]
        runner_up = others.max(initial=0.0)
        # distinct modes of similar shapes (MAC 0.9 between the two bearing modes of a
        # gas-bearing rotor) are told apart by the best match staying close to 1: the
        # step is ambiguous only when the best match is not clearly closer than the next
        ambiguous |= best[j] < MAC_CLEAR or 1.0 - best[j] > GAP_RATIO * (1.0 - runner_up)
    lost = best < MAC_LOST
    index[lost] = -1
    return index, best, ambiguous


def _step(model, bearings, n_cand, a: _Modes, follow: np.ndarray, speed: float, depth=0,
          whirl="synchronous"):
    """Follow the modes a[follow] (-1: lost) to ``speed``: (_Modes there, indices of
    the followed modes in it, worst MAC of each over the sub-steps)."""
    live = follow >= 0
    b = _Modes(model, bearings, speed, n_cand, whirl)
    index, best, ambiguous = _match(a.shapes[:, follow[live]], b)
    if ambiguous and depth < MAX_HALVINGS:
        mid, follow_mid, mac_1 = _step(model, bearings, n_cand, a, follow,
                                       0.5 * (a.speed + speed), depth + 1, whirl)
        b, follow_b, mac_2 = _step(model, bearings, n_cand, mid, follow_mid, speed,
                                   depth + 1, whirl)
        return b, follow_b, np.fmin(mac_1, mac_2)
    out = np.full(follow.shape, -1)
    worst = np.full(follow.shape, np.nan)
    out[live], worst[live] = index, np.where(index >= 0, best, np.nan)
    return b, out, worst


def campbell(model, bearings: Sequence, speeds: Sequence[float], n_modes: int,
             neutral_tol: float = modal.NEUTRAL_TOL, progress=None,
             whirl: str = "synchronous") -> CampbellResult:
    """Follow the first ``n_modes`` modes at speeds[0] over ``speeds`` [rad/s]
    (ascending); see the module docstring. bearings, whirl: as for ``modal.eigen``
    (``whirl="modal"``: every candidate mode at its own whirl frequency);
    progress(k, n): called after each speed."""
    speeds = np.asarray(speeds, dtype=float)
    if speeds.ndim != 1 or len(speeds) < 1 or np.any(np.diff(speeds) <= 0):
        raise ValueError("speeds must be ascending")
    n_cand = 2 * n_modes + 2
    n_speed = len(speeds)
    first = _Modes(model, bearings, speeds[0], n_cand, whirl)
    ndof = first.shapes.shape[0]
    lam = np.full((n_speed, n_modes), complex(np.nan, np.nan))
    ff = np.full((n_speed, n_modes), np.nan)
    direction = np.zeros((n_speed, n_modes), np.int8)
    worst = np.full((n_speed, n_modes), np.nan)
    shapes = np.full((n_speed, ndof, n_modes), complex(np.nan, np.nan))
    follow = np.arange(n_modes)
    follow[follow >= len(first.lam)] = -1
    worst[0, follow >= 0] = 1.0
    here = first
    for i in range(n_speed):
        if i:
            here, follow, worst[i] = _step(model, bearings, n_cand, here, follow, speeds[i],
                                           whirl=whirl)
        live = follow >= 0
        lam[i, live] = here.lam[follow[live]]
        ff[i, live] = here.ff[follow[live]]
        w = here.whirl[follow[live]]
        direction[i, live] = np.select([w == "forward", w == "backward"], [1, -1], 0)
        shapes[i][:, live] = here.shapes[:, follow[live]]
        if progress is not None:
            progress(i + 1, n_speed)
    wd = lam.imag
    dec = -2 * np.pi * lam.real / wd
    zeta = -lam.real / np.abs(lam)

    def mode_at(speed, i, j):
        """Mode j between speeds[i] and speeds[i + 1]: the candidate at ``speed`` whose
        shape matches its shape at either end best."""
        b = _Modes(model, bearings, speed, n_cand, whirl)
        m = np.fmax(mac(shapes[i][:, [j]], b.shapes)[0],
                    mac(shapes[i + 1][:, [j]], b.shapes)[0])
        return b, int(np.argmax(m))

    crit, crit_mode = [], []
    for j in range(n_modes):
        excitable = ff[:, j] >= 0.5 - modal.WHIRL_TOL
        g = wd[:, j] - speeds
        for i in range(n_speed - 1):
            if excitable[i] and excitable[i + 1] and g[i] > 0 >= g[i + 1]:
                def h(s, i=i, j=j):
                    b, k = mode_at(s, i, j)
                    return b.lam[k].imag - s
                crit.append(_root(h, speeds[i], speeds[i + 1], g[i], g[i + 1]))
                crit_mode.append(j)
    order = np.argsort(crit, kind="stable")
    threshold, from_start = _threshold(speeds, dec, neutral_tol, mode_at)
    return CampbellResult(speeds, lam, wd, dec, zeta, ff, direction, worst,
                          np.asarray(crit, float)[order], np.asarray(crit_mode, int)[order],
                          threshold, from_start, shapes)


def _root(f, a, b, fa, fb) -> float:
    """Brent's method on f in [a, b] (f(a) = fa, f(b) = fb); linear interpolation when
    f fails to bracket at the ends (a mode identified differently at a trial speed)."""
    if fb == 0:
        return float(b)
    try:
        return float(brentq(f, a, b, xtol=1e-10 * max(abs(a), abs(b), 1.0), rtol=1e-14))
    except ValueError:
        return float(a + (b - a) * fa / (fa - fb))


def _threshold(speeds, dec, neutral_tol, mode_at):
    """(first speed where a followed mode's log decrement falls below -neutral_tol,
    refined by root finding; unstable at speeds[0]?)."""
    g = np.where(np.isfinite(dec), dec + neutral_tol, np.inf)
    if np.any(g[0] < 0):
        return float("nan"), True
    for i in range(len(speeds) - 1):
        down = np.flatnonzero((g[i] >= 0) & (g[i + 1] < 0))
        if down.size:
            candidates = []
            for j in down:
                def h(s, i=i, j=j):
                    b, k = mode_at(s, i, j)
                    return -2 * np.pi * b.lam[k].real / b.lam[k].imag + neutral_tol
                candidates.append(_root(h, speeds[i], speeds[i + 1], g[i, j], g[i + 1, j]))
            return float(min(candidates)), False
    return float("nan"), False
