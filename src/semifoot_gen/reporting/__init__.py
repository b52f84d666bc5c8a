"""Reproducing the paper: figures, the claims report, output files with provenance, the printed matrices."""
