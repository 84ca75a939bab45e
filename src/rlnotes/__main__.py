"""``python -m rlnotes lab`` / ``python -m rlnotes doctor``: see :mod:`rlnotes.cli`."""

from rlnotes.cli.main import main

if __name__ == "__main__":
    raise SystemExit(main())
