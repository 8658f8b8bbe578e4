"""Upper bounds on what a run may ask for, so that a mistyped number ends in one clear error
line instead of an allocation failure or a run that never ends."""

#: Most iterations of one run. A run keeps a few float64 values of history per iteration
#: (24 bytes today, 2.4 GB at this bound); longer searches should use a time limit.
MAX_ITERATIONS = 100_000_000
