"""Atomic flags for the compiled fleet loops: threads that share out the boats of a span as they go.

numba's parallel loops hand each thread a fixed share of the iterations (its ``parallel_chunksize`` does
not change that under the OpenMP and workqueue threading layers), so a thread whose boats cost more in
one span, or that the host holds back, keeps the other waiting at the end of it. ``fetch_add`` is LLVM's
``atomicrmw add`` (sequentially consistent) on one element of an int64 array. Each boat of a span has a
flag: a thread tries its own boats first, then every boat from the last down (``try_boat``), and sails
those whose flag it is the first to raise, so that every boat is sailed once, by whichever thread gets
to her first. Which thread sails a boat changes no result.

numba's analysis of a parallel loop does not know that the call writes the array: an element of it read
after the loop in the same function may be the value from before it. The fleet loops only ever touch the
array through ``fetch_add`` inside the loop and reset it before the next.
"""

from __future__ import annotations

from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic


@intrinsic
def fetch_add(typingctx, arr, idx, val):
    """``arr[idx] += val`` atomically; returns the value before the addition (arr: a 1-D int64 array)."""
    if not (isinstance(arr, types.Array) and arr.dtype == types.int64 and arr.ndim == 1):
        return None
    sig = types.int64(arr, types.intp, types.int64)

    def codegen(context, builder, signature, args):
        aryty = signature.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary, [args[1]])
        return builder.atomic_rmw("add", ptr, args[2], "seq_cst")

    return sig, codegen


@njit(cache=True, inline="always")
def own_boats(j, nt, nb):
    """How many boats thread j of nt has of its own among nb: boats j, j + nt, ..."""
    return (nb - j + nt - 1) // nt


@njit(cache=True, inline="always")
def try_boat(q, own, j, nt, nb):
    """The boat thread j tries at its q-th try (q < own + nb): its own boats first (each boat stays on one
    thread while the threads keep pace, and her rows in that core's cache), then, from the last boat down,
    any boat: the ones no thread has taken yet (``fetch_add`` on the span's ``taken`` flags) are hers."""
    return j + q * nt if q < own else nb - 1 - (q - own)
