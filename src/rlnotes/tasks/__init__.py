"""The notebooks' exercises, one module per notebook: ``from rlnotes.tasks import td_learning as
tasks``.

Every checker is a module attribute named as in the notebook, so a check cell is one line:
``tasks.td_update.check(td_update)`` for an :class:`~rlnotes.exercises.Exercise` (its reference
solution is the function of that name, decorated with ``@exercise``, and computes the expected
values with the package's learners), ``tasks.first_episode_changes.check(1)`` for a
:class:`~rlnotes.exercises.Prediction`, ``tasks.incomplete_episodes.check("c")`` for a
:class:`~rlnotes.exercises.Choice`. Each module collects its checkers in
``EXERCISES = checkers(globals(), Exercise, ...)``.
"""
