"""Exports of the spec to simulators (gz-sim, UUV Simulator) and files (MSS MAT, JSON)."""
