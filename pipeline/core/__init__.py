"""Spec I/O, typed blocks, the ownership rule, provenance, diff and atomic writes."""
