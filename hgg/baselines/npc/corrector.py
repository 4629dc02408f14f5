"""The NPC's corrector, compiled with numba and batched over episodes.

:func:`solve_sigma` finds the bank magnitude now, sigma_0, with a safeguarded secant iteration
(regula falsi, Illinois variant, once a bracket is known) so that the signed range to go at the
target energy is zero; :func:`correct_batch` runs it for every episode of a batch, and also
one secant step on ``alpha_f`` (two solves: at ``alpha_f`` and ``alpha_f + d_alpha``) so that
the altitude at the target energy is the target altitude, which with the energy fixed also
makes the speed the target speed. :func:`terminal_newton` is the terminal phase's law (bank and
alpha_f for zero predicted cross-range and the target altitude where the vehicle passes the
target); :func:`terminal_signs` and :func:`terminal_alpha` serve the older reversal-only law. Every solve asks the predictor (:func:`hgg.baselines.npc.predictor.predict_one`)
where a trial profile ends; the constant vector ``pc`` and the prediction's outputs are laid
out as that module says (``Q_*``, ``O_*``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from hgg.baselines.npc.predictor import (
    NO,
    O_H,
    O_HX,
    O_OK,
    O_S,
    O_T,
    O_XR,
    Q_AF_MAX,
    Q_AF_MIN,
    Q_AF_STEP,
    Q_DALPHA,
    Q_HTARG,
    Q_ITERS,
    Q_SIGMAX,
    Q_TOL,
    predict_one,
)
from hgg.core._jit import FASTMATH, jit

__all__ = [
    "solve_sigma",
    "correct_batch",
    "correct_batch_parallel",
    "terminal_signs",
    "terminal_alpha",
    "terminal_newton",
]


@jit
def _residual(out):  # type: ignore[no-untyped-def]
    """The corrector's residual: the signed range to go at e_f; a prediction that never
    reaches e_f (a skip-out) counts as an overshoot of at least 1000 km."""
    return out[O_S] if out[O_OK] > 0.0 else min(out[O_S], -1.0e6)


@jit
def _illinois(x0, tlon, tlat, sign0, alpha_f, kL, kD, pc, out, lo_p, lo_f, hi_p, hi_f, n_max,  # type: ignore[no-untyped-def]
              bo, g_best):
    """Regula falsi (Illinois variant) on a bracket f(lo_p) < 0 < f(hi_p) of the range to go.

    ``bo`` receives the outputs of every prediction whose |residual| beats ``g_best`` (the
    caller's best so far), so the caller need not predict its best point again.

    Returns (best sigma_0, its residual, predictions made)."""
    tol = pc[Q_TOL]
    best_p, best_f = (lo_p, lo_f) if abs(lo_f) < abs(hi_f) else (hi_p, hi_f)
    side = 0
    n = 0
    while n < n_max and abs(best_f) >= tol:
        p2 = lo_p - lo_f * (hi_p - lo_p) / (hi_f - lo_f)
        predict_one(x0, tlon, tlat, sign0, p2, alpha_f, kL, kD, pc, out)
        f2 = _residual(out)
        n += 1
        if abs(f2) < g_best:
            g_best = abs(f2)
            bo[:] = out
        if abs(f2) < abs(best_f):
            best_p, best_f = p2, f2
        if f2 < 0.0:
            lo_p, lo_f = p2, f2
            if side == -1:
                hi_f *= 0.5
            side = -1
        else:
            hi_p, hi_f = p2, f2
            if side == 1:
                lo_f *= 0.5
            side = 1
    return best_p, best_f, n


@jit
def _scan(x0, tlon, tlat, sign0, alpha_f, kL, kD, pc, out, bo, g_best):  # type: ignore[no-untyped-def]
    """Bracket sigma_0 on a grid from the largest bank down (5 deg apart) and refine it.

    The range to go at e_f grows with the bank magnitude except where a shallow bank lets
    the vehicle skip out (then it never reaches e_f in the prediction's time): scanning
    from the steep end takes the first sign change, nearest to it and away from the skip
    region, where long, looping predicted glides make the residual erratic. ``bo`` and
    ``g_best`` as for :func:`_illinois`.
    """
    smax = pc[Q_SIGMAX]
    step = 5.0 * math.pi / 180.0
    p_hi = smax
    predict_one(x0, tlon, tlat, sign0, p_hi, alpha_f, kL, kD, pc, out)
    f_hi = _residual(out)
    n = 1
    if abs(f_hi) < g_best:
        g_best = abs(f_hi)
        bo[:] = out
    best_p, best_f = p_hi, f_hi
    p = smax
    while p > 0.0:
        p = max(0.0, p - step)
        predict_one(x0, tlon, tlat, sign0, p, alpha_f, kL, kD, pc, out)
        f = _residual(out)
        n += 1
        if abs(f) < g_best:
            g_best = abs(f)
            bo[:] = out
        if abs(f) < abs(best_f):
            best_p, best_f = p, f
        if f_hi > 0.0 and f <= 0.0:
            bp, bf, m = _illinois(x0, tlon, tlat, sign0, alpha_f, kL, kD, pc, out, p, f, p_hi,
                                  f_hi, 2 * int(pc[Q_ITERS]), bo, g_best)
            n += m
            if abs(bf) < abs(best_f):
                best_p, best_f = bp, bf
            break
        p_hi, f_hi = p, f
    return best_p, best_f, n


@jit
def solve_sigma(x0, tlon, tlat, sign0, guess, alpha_f, kL, kD, pc, out):  # type: ignore[no-untyped-def]
    """Bank magnitude now, sigma_0 [rad], that zeroes the predicted range to go at the target
    energy: secant steps from ``guess``, regula falsi (Illinois) once the root is bracketed,
    sigma_0 kept in [0, pc[Q_SIGMAX]]. A negative ``guess``, or a secant search that ends
    more than 20 tolerances off, falls back to :func:`_scan`. A prediction that does not
    reach the target energy (a skip-out) counts as a large overshoot.

    Returns:
        (sigma_0, residual [m], predictions made); ``out`` holds the prediction at sigma_0.
    """
    s0, f, n, _slope = _solve(x0, tlon, tlat, sign0, guess, alpha_f, kL, kD, pc, out, 0.0)
    return s0, f, n


@jit
def _solve(x0, tlon, tlat, sign0, guess, alpha_f, kL, kD, pc, out, slope):  # type: ignore[no-untyped-def]
    """:func:`solve_sigma`, with a known sensitivity: a ``slope`` > 0 (d range to go /
    d sigma_0 [m/rad], from an earlier solve) sets the first secant step (a Newton step with
    the old slope) in place of the fixed 0.05 rad one; 0 keeps the fixed step.

    Returns:
        (sigma_0, residual [m], predictions made, the last secant slope [m/rad], 0 if none).
    """
    smax = pc[Q_SIGMAX]
    tol = pc[Q_TOL]
    n_it = int(pc[Q_ITERS])
    n = 0
    best_p, best_f = 0.0, 1e18
    new_slope = 0.0
    bo = np.empty(NO)  # the outputs of the best prediction so far
    if guess >= 0.0:
        p0 = min(smax, max(0.0, guess))
        predict_one(x0, tlon, tlat, sign0, p0, alpha_f, kL, kD, pc, out)
        f0 = _residual(out)
        n = 1
        best_p, best_f = p0, f0
        bo[:] = out
        if abs(f0) >= tol:
            # range to go at e_f grows with the bank: undershoot (f > 0) asks for less bank
            if slope > 0.0:
                p1 = p0 - min(0.35, max(-0.35, f0 / slope))
            else:
                p1 = p0 - 0.05 if f0 > 0.0 else p0 + 0.05
            p1 = min(smax, max(0.0, p1))
            if p1 == p0:
                p1 = p0 + 0.05 if p0 <= 0.0 else p0 - 0.05
            predict_one(x0, tlon, tlat, sign0, p1, alpha_f, kL, kD, pc, out)
            f1 = _residual(out)
            n += 1
            if abs(f1) < abs(best_f):
                best_p, best_f = p1, f1
                bo[:] = out
            while True:
                if p1 != p0 and out[O_OK] > 0.0:
                    new_slope = (f1 - f0) / (p1 - p0)
                if n >= n_it or abs(best_f) < tol:
                    break
                if f0 * f1 < 0.0:
                    lo_p, lo_f, hi_p, hi_f = (p0, f0, p1, f1) if f0 < f1 else (p1, f1, p0, f0)
                    bp, bf, m = _illinois(x0, tlon, tlat, sign0, alpha_f, kL, kD, pc, out,
                                          lo_p, lo_f, hi_p, hi_f, n_it - n, bo, abs(best_f))
                    n += m
                    if abs(bf) < abs(best_f):
                        best_p, best_f = bp, bf
                    break
                df = f1 - f0
                if df == 0.0:
                    break
                p2 = p1 - f1 * (p1 - p0) / df
                p2 = min(p1 + 0.35, max(p1 - 0.35, p2))
                p2 = min(smax, max(0.0, p2))
                if p2 == p1:
                    break
                predict_one(x0, tlon, tlat, sign0, p2, alpha_f, kL, kD, pc, out)
                f2 = _residual(out)
                n += 1
                if abs(f2) < abs(best_f):
                    best_p, best_f = p2, f2
                    bo[:] = out
                p0, f0, p1, f1 = p1, f1, p2, f2
    if abs(best_f) > 20.0 * tol:
        sp, sf, m = _scan(x0, tlon, tlat, sign0, alpha_f, kL, kD, pc, out, bo, abs(best_f))
        n += m
        if abs(sf) < abs(best_f):
            best_p, best_f = sp, sf
    # the best prediction's outputs were kept as it was made (the same numbers a new
    # prediction at best_p would give)
    out[:] = bo
    return best_p, best_f, n, new_slope


@jit
def _correct_one(i, X, TGT, SIGN, SIG0, AF, KL, KD, FULL, pc, OUT, NPRED, SLOPE, DHDA, SIDE,  # type: ignore[no-untyped-def]
                 cprm):
    out = np.empty(NO)
    x0 = X[i]
    tlon, tlat = TGT[i, 0], TGT[i, 1]
    reuse = cprm[0] > 0.0
    s0, _f, n, slope = _solve(x0, tlon, tlat, SIGN[i], SIG0[i], AF[i], KL[i], KD[i], pc, out,
                              SLOPE[i] if reuse else 0.0)
    if reuse and slope > 0.0:
        SLOPE[i] = slope
    for j in range(NO):
        OUT[i, j] = out[j]
    SIG0[i] = s0
    h0 = out[O_H] - pc[Q_HTARG]
    if FULL[i] and abs(h0) >= cprm[1]:
        # second degree of freedom: one secant step on alpha_f for the target altitude at
        # e_f (used from the next cycle on), its slope dh/d(alpha_f) along zero range to go
        # from a second solve at alpha_f + d_alpha, or, where SIDE is off and a slope is
        # known, the slope of an earlier cycle
        if SIDE[i] or DHDA[i] == 0.0:
            da = pc[Q_DALPHA]
            a1 = AF[i] + da if AF[i] + da <= pc[Q_AF_MAX] else AF[i] - da
            out2 = np.empty(NO)
            _s1, _f1, n2, _sl = _solve(x0, tlon, tlat, SIGN[i], s0, a1, KL[i], KD[i], pc,
                                       out2, SLOPE[i] if reuse else 0.0)
            n += n2
            dh = out2[O_H] - pc[Q_HTARG] - h0
            stepped = abs(dh) > 1.0 and out2[O_OK] > 0.0
            if stepped:
                DHDA[i] = dh / (a1 - AF[i])
                step = -h0 * (a1 - AF[i]) / dh
        else:
            stepped = True
            step = -h0 / DHDA[i]
        if stepped:
            step = min(pc[Q_AF_STEP], max(-pc[Q_AF_STEP], step))
            AF[i] = min(pc[Q_AF_MAX], max(pc[Q_AF_MIN], AF[i] + step))
    NPRED[i] = n


@jit
def correct_batch(X, TGT, SIGN, SIG0, AF, KL, KD, ACTIVE, FULL, pc, OUT, NPRED, SLOPE, DHDA,  # type: ignore[no-untyped-def]
                  SIDE, cprm):
    """Run the corrector for every active episode of a batch, in place.

    Args:
        X: (N, 8) navigation states (see :func:`predict_one`).
        TGT: (N, 2) target longitude, latitude [rad].
        SIGN: (N,) current bank signs.
        SIG0: (N,) sigma_0 [rad]: the warm start in, the solution out.
        AF: (N,) alpha_f [rad], updated by one secant step where ``FULL``.
        KL, KD: (N,) lift and drag ratio estimates.
        ACTIVE: (N,) bool, episodes to correct.
        FULL: (N,) bool, episodes whose alpha_f is also corrected.
        pc: predictor constants.
        OUT: (N, NO) the final prediction of each episode.
        NPRED: (N,) int64, predictions made.
        SLOPE: (N,) d range to go / d sigma_0 of the last solve [m/rad] (0: none yet), read
            and updated where ``cprm[0]`` > 0.
        DHDA: (N,) d altitude at e_f / d alpha_f along zero range to go [m/rad] (0: none
            yet), updated by every alpha_f side-solve.
        SIDE: (N,) bool, episodes whose alpha_f step comes from a new side-solve (elsewhere
            from ``DHDA`` where it is known).
        cprm: (2,) reuse the sigma_0 slope (> 0: yes); |altitude error| at e_f below which
            alpha_f is left as it is [m] (0: always stepped).
    """
    for i in range(X.shape[0]):
        if ACTIVE[i]:
            _correct_one(i, X, TGT, SIGN, SIG0, AF, KL, KD, FULL, pc, OUT, NPRED, SLOPE, DHDA,
                         SIDE, cprm)


@njit(cache=True, parallel=True, fastmath=FASTMATH, error_model="numpy")
def correct_batch_parallel(X, TGT, SIGN, SIG0, AF, KL, KD, ACTIVE, FULL, pc, OUT, NPRED, SLOPE,  # type: ignore[no-untyped-def]
                           DHDA, SIDE, cprm):
    """:func:`correct_batch` with the episodes spread over numba's threads (same results:
    each episode's solve reads and writes only its own rows)."""
    for i in prange(X.shape[0]):
        if ACTIVE[i]:
            _correct_one(i, X, TGT, SIGN, SIG0, AF, KL, KD, FULL, pc, OUT, NPRED, SLOPE, DHDA,
                         SIDE, cprm)


@jit
def terminal_signs(X, TGT, SIGN, SIG0, AF, KL, KD, ACTIVE, pc, XR):  # type: ignore[no-untyped-def]
    """Cross-range where the vehicle passes the target [m], predicted with the bank held to
    the end with its sign kept (XR[:, 0]) and reversed now (XR[:, 1]), for the terminal
    lateral logic (two predictions per active episode)."""
    out = np.empty(NO)
    for i in range(X.shape[0]):
        if not ACTIVE[i]:
            continue
        s = 1.0 if SIGN[i] >= 0.0 else -1.0
        predict_one(X[i], TGT[i, 0], TGT[i, 1], s, SIG0[i], AF[i], KL[i], KD[i], pc, out, True)
        XR[i, 0] = out[O_XR]
        predict_one(X[i], TGT[i, 0], TGT[i, 1], -s, SIG0[i], AF[i], KL[i], KD[i], pc, out,
                    True)
        XR[i, 1] = out[O_XR]


@jit
def terminal_alpha(X, TGT, SIGN, SIG0, AF, KL, KD, ACTIVE, pc, HX):  # type: ignore[no-untyped-def]
    """Terminal altitude control: with the bank magnitude frozen and its sign held, secant
    steps on alpha_f (which sets the AoA near the end) so that the altitude where the
    vehicle passes the target is the target altitude. AF is updated in place; HX receives
    the predicted altitude error there [m]."""
    out = np.empty(NO)
    lo, hi = pc[Q_AF_MIN], pc[Q_AF_MAX]
    for i in range(X.shape[0]):
        if not ACTIVE[i]:
            continue
        s = 1.0 if SIGN[i] >= 0.0 else -1.0
        a0 = AF[i]
        predict_one(X[i], TGT[i, 0], TGT[i, 1], s, SIG0[i], a0, KL[i], KD[i], pc, out, True)
        f0 = out[O_HX] - pc[Q_HTARG]
        best_a, best_f = a0, f0
        a1 = a0 + pc[Q_DALPHA] if f0 < 0.0 else a0 - pc[Q_DALPHA]
        a1 = min(hi, max(lo, a1))
        for _ in range(3):
            if abs(best_f) < 0.25 * pc[Q_TOL] or a1 == a0:
                break
            predict_one(X[i], TGT[i, 0], TGT[i, 1], s, SIG0[i], a1, KL[i], KD[i], pc, out,
                        True)
            f1 = out[O_HX] - pc[Q_HTARG]
            if abs(f1) < abs(best_f):
                best_a, best_f = a1, f1
            if f1 == f0:
                break
            a2 = a1 - f1 * (a1 - a0) / (f1 - f0)
            a2 = min(hi, max(lo, min(a1 + 0.1, max(a1 - 0.1, a2))))
            a0, f0, a1 = a1, f1, a2
        AF[i] = best_a
        HX[i] = best_f


@jit
def _pass_point(x0, tlon, tlat, b, af, kL, kD, pc, out):  # type: ignore[no-untyped-def]
    """(cross-range [m], altitude error [m]) where the vehicle passes the target, with the
    signed bank ``b`` [rad] (its sign the side, its magnitude held) and ``af`` to the end."""
    s = 1.0 if b >= 0.0 else -1.0
    predict_one(x0, tlon, tlat, s, abs(b), af, kL, kD, pc, out, True)
    return out[O_XR], out[O_HX] - pc[Q_HTARG]


@jit
def _newton_one(x0, tlon, tlat, b0, a0, kL, kD, pc, prm, out):  # type: ignore[no-untyped-def]
    """Damped Newton iteration on (signed bank, alpha_f) for one episode; see
    :func:`terminal_newton`. Returns (bank, alpha_f, cross-range, altitude error,
    predictions)."""
    smax, lo, hi = pc[Q_SIGMAX], pc[Q_AF_MIN], pc[Q_AF_MAX]
    tol_x, tol_h, step_b, step_a, db, da, iters = prm[0], prm[1], prm[2], prm[3], prm[4], \
        prm[5], int(prm[6])
    x, h = _pass_point(x0, tlon, tlat, b0, a0, kL, kD, pc, out)
    n = 1
    b, a = b0, a0
    if abs(x) < tol_x and abs(h) < tol_h:
        return b, a, x, h, n
    # finite-difference Jacobian of (cross-range, altitude error), stepping inwards
    bb = b0 + db if b0 + db <= smax else b0 - db
    aa = a0 + da if a0 + da <= hi else a0 - da
    xb, hb = _pass_point(x0, tlon, tlat, bb, a0, kL, kD, pc, out)
    xa, ha = _pass_point(x0, tlon, tlat, b0, aa, kL, kD, pc, out)
    n += 2
    j11, j21 = (xb - x) / (bb - b0), (hb - h) / (bb - b0)
    j12, j22 = (xa - x) / (aa - a0), (ha - h) / (aa - a0)
    det = j11 * j22 - j12 * j21
    for _ in range(iters):
        # chord Newton (the Jacobian is kept); a near-singular Jacobian falls back to the
        # diagonal (bank for cross-range, alpha_f for altitude)
        if abs(det) > 1e-3 * abs(j11 * j22) and det != 0.0:
            d_b = (-x * j22 + h * j12) / det
            d_a = (-h * j11 + x * j21) / det
        else:
            d_b = -x / j11 if j11 != 0.0 else 0.0
            d_a = -h / j22 if j22 != 0.0 else 0.0
        # one scale for both components keeps the step along the Newton direction
        w = min(1.0, step_b / max(abs(d_b), 1e-12), step_a / max(abs(d_a), 1e-12))
        improved = False
        for _half in range(3):  # backtracking: halve a step that does not improve
            b1 = min(smax, max(-smax, b + w * d_b))
            a1 = min(hi, max(lo, a + w * d_a))
            x1, h1 = _pass_point(x0, tlon, tlat, b1, a1, kL, kD, pc, out)
            n += 1
            if abs(x1) + abs(h1) < abs(x) + abs(h):
                improved = True
                break
            w *= 0.5
        if not improved:
            break
        b, a, x, h = b1, a1, x1, h1
        if abs(x) < tol_x and abs(h) < tol_h:
            break
    return b, a, x, h, n


@jit
def terminal_newton(X, TGT, SIGN, SIG0, AF, KL, KD, ACTIVE, pc, prm, RES):  # type: ignore[no-untyped-def]
    """Terminal law: the signed bank b = sign x |sigma| and alpha_f, both held to the end,
    that make the predicted cross-range where the vehicle passes the target zero and the
    altitude there the target altitude.

    A damped chord-Newton iteration on the 2 x 2 system from the bank and alpha_f in force:
    one prediction at the current point, two finite-difference predictions for the
    Jacobian, then up to ``prm[6]`` steps (each clipped to ``prm[2]``, ``prm[3]`` rad),
    stopping when the cross-range is within ``prm[0]`` m and the altitude error within
    ``prm[1]`` m, or when a step does not reduce |cross-range| + |altitude error|. Solving
    both together is what keeps the bank magnitude (which also sets the vertical lift) and
    alpha_f (which also sets the lateral lift) from undoing each other. A bank through zero
    is a reversal, slewed in the prediction as in flight.

    Args:
        X, TGT, KL, KD, ACTIVE, pc: as :func:`correct_batch` (``pc`` with the terminal step).
        SIGN, SIG0, AF: (N,) bank sign, magnitude [rad] and alpha_f [rad], updated in place.
        prm: (7,) tolerances on cross-range and altitude [m], largest bank and alpha_f
            steps [rad], finite-difference steps of bank and alpha_f [rad], iterations.
        RES: (N, 4) written: predicted cross-range [m], altitude error [m] at the pass,
            predictions made, predicted time to go [s].
    """
    out = np.empty(NO)
    for i in range(X.shape[0]):
        if not ACTIVE[i]:
            continue
        s = 1.0 if SIGN[i] >= 0.0 else -1.0
        b, a, x, h, n = _newton_one(X[i], TGT[i, 0], TGT[i, 1], s * SIG0[i], AF[i], KL[i],
                                    KD[i], pc, prm, out)
        SIGN[i] = 1.0 if b >= 0.0 else -1.0
        SIG0[i] = abs(b)
        AF[i] = a
        RES[i, 0], RES[i, 1], RES[i, 2], RES[i, 3] = x, h, n, out[O_T]
