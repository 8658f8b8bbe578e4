"""``borrowed(array)``: the same array without its reference count, for the walk's ``ctx``.

numba counts references to every array it hands around; the counts are atomic operations,
and its pruning pass leaves many of them in a loop whose inlined step functions store into
arrays taken from a tuple (a store through ``ctx.last_slot`` in LTOS's step, or one through
an unused ``ctx.eta``, slowed the whole walk). An array whose memory-info pointer is null is
never counted. The kernel's own arrays keep the memory alive for the whole call.
"""

from __future__ import annotations

from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic


@intrinsic
def borrowed(typingctx, array):
    """A view of ``array`` that numba does not reference-count (the caller keeps it alive)."""
    if not isinstance(array, types.Array):
        return None

    def codegen(context, builder, signature, args):
        view = context.make_array(array)(context, builder, args[0])
        view.meminfo = cgutils.get_null_value(view.meminfo.type)
        view.parent = cgutils.get_null_value(view.parent.type)
        return view._getvalue()

    return array(array), codegen


@njit(inline="always")
def ants(state):
    """The per-ant state array ``A`` as step functions read it (``A[k].alpha``); the
    plain-Python path views it as a record array instead."""
    return state
