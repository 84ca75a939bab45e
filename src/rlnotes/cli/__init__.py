"""The command line and its tooling, apart from the learners: ``python -m rlnotes lab`` (a
JupyterLab server on the notebooks, :mod:`rlnotes.cli.labserver`) and ``python -m rlnotes
doctor`` (installation checks with fixes, :mod:`rlnotes.cli.doctor`)."""
