"""Fixed-step classical fourth-order Runge–Kutta, compiled, knowing nothing about yachts.

``rk4_step(f, t, y, dt, args, work)`` advances ``y`` in place by one step of the ODE dy/dt = f(t, y)
where ``f(t, y, args, dy)`` writes the derivative into ``dy``. ``work`` is a preallocated (5, n)
array (k1..k4 and a stage buffer), so a step allocates nothing. Seed paper §3.2 ("a standard fourth
order Runge-Kutta solver"); DESIGN §3.1–3.2.
"""

import numpy as np
from numba import njit


def new_work(n: int) -> np.ndarray:
    """Workspace for ``rk4_step`` on a state of length ``n``."""
    return np.zeros((5, n))


@njit(cache=True)
def rk4_stage(y, k, h, out):
    """The stage state out = y + h k (stage 2 and 3 with h = dt/2, stage 4 with h = dt)."""
    for i in range(y.shape[0]):
        out[i] = y[i] + h * k[i]


@njit(cache=True)
def rk4_combine(y, work, dt):
    """The RK4 update y += dt/6 (k1 + 2 k2 + 2 k3 + k4) with k1..k4 in work[0..3]."""
    c = dt / 6.0
    k1 = work[0]
    k2 = work[1]
    k3 = work[2]
    k4 = work[3]
    for i in range(y.shape[0]):
        y[i] += c * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=True, inline="always")
def rk4_stages(f, t, y, dt, args, work, have_k1):
    """One RK4 step of size ``dt`` from ``t``, the four stages in a loop with one call site of ``f``.

    The one RK4 stage loop of layline (DESIGN rule 1): ``rk4_step``, the steady-wind step of
    ``yacht.dynamics`` and the race kernel's step of a boat are this loop with their own right-hand
    side (an ``inline="always"`` function is inlined once, at the single call site). ``have_k1``:
    ``work[0]`` already holds the first stage's derivative at (t, y), which is then not evaluated again.
    """
    h = 0.5 * dt
    ys = work[4]
    for st in range(4):
        if st == 0:
            if have_k1:
                continue
            ts = t
            for i in range(y.shape[0]):
                ys[i] = y[i]
        elif st == 3:
            ts = t + dt
            rk4_stage(y, work[2], dt, ys)
        else:
            ts = t + h
            rk4_stage(y, work[st - 1], h, ys)
        f(ts, ys, args, work[st])
    rk4_combine(y, work, dt)


@njit(cache=True)
def rk4_step(f, t, y, dt, args, work):
    """One RK4 step of size ``dt`` from ``t``; ``y`` is updated in place (``rk4_stages``)."""
    rk4_stages(f, t, y, dt, args, work, False)


@njit(cache=True)
def rk4_run(f, t0, y, dt, n_steps, args, work):
    """``n_steps`` RK4 steps from ``t0``; returns the final time. ``y`` is updated in place."""
    t = t0
    for _ in range(n_steps):
        rk4_step(f, t, y, dt, args, work)
        t += dt
    return t
