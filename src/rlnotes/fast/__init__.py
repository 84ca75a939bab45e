"""Fast twins of the readable learners: the same algorithms, vectorised over many runs.

A student never needs this package: every learner a notebook shows is a plain loop in
:mod:`rlnotes.control`, :mod:`rlnotes.td`, :mod:`rlnotes.bandits`, ... Figures that average
thousands of runs, and sliders that precompute a window of values, call the twins here.
Each twin has a test that proves it equal to its readable function (``tests/test_fast_*.py``):
run ``i`` of a twin is bit for bit the readable function called with run ``i``'s random stream.
"""
