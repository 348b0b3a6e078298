"""Benchmark and study scripts, run on demand from the repository root as
``python -m validation.NAME`` (they write into ``validation/out/``)."""
