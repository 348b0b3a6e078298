"""Physiological scenes in physical units (issue 22): their data and inputs.

``inflow``: the benchmark's periodic inflows (Boileau et al. 2015), package data in
``data/`` with its provenance (``data/README.md``).
"""
