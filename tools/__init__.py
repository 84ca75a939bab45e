"""Course tooling run from the Makefile (``python -m tools.handout``): not part of rlnotes."""
