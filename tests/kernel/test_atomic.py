"""The atomic counter the lockstep fleet's threads share out a span's boats with (``kernel.atomic``)."""

import numpy as np
from numba import njit, prange

from layline.kernel.atomic import fetch_add


@njit(parallel=True)
def _count(n):
    ctr = np.zeros(1, dtype=np.int64)
    seen = np.zeros(2, dtype=np.int64)
    for j in prange(2):
        last = 0
        for _ in range(n):
            last = fetch_add(ctr, 0, 1)
        seen[j] = last
    return ctr, seen  # the array: numba does not see the intrinsic write it (kernel.atomic)


@njit(parallel=True)
def _claim(n):
    """Two threads try every boat, in opposite orders: who took each."""
    taken = np.zeros(n, dtype=np.int64)
    who = np.full(n, -1, dtype=np.int64)
    for j in prange(2):
        for q in range(n):
            b = q if j == 0 else n - 1 - q
            if fetch_add(taken, b, 1) == 0:
                who[b] = j
    return taken, who


def test_two_threads_adding_lose_no_addition():
    total, last = _count(200_000)
    assert total[0] == 400_000  # a plain += from two threads loses some
    assert last.max() == 399_999  # the value before the last addition


def test_each_boat_is_taken_by_exactly_one_thread():
    taken, who = _claim(1001)
    assert np.all(taken == 2)  # both threads tried each
    assert np.all(who >= 0)  # and one of them took it


def test_fetch_add_returns_the_value_before_and_adds():
    @njit
    def one():
        a = np.array([5, 7], dtype=np.int64)
        before = fetch_add(a, 1, 3)
        return before, a[1]

    assert one() == (7, 10)
