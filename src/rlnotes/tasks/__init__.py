"""The notebooks' exercises, one module per notebook.

Each module defines :class:`rlnotes.exercises.Exercise` objects (cases, hint, and a reference
from the learners), so a notebook's check cell is one line:
``tasks.td_learning.td_update.check(td_update)``.
Each module collects its checkers in ``EXERCISES = checkers(globals(), Exercise, ...)``.
"""
