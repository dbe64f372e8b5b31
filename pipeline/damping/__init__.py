"""Damping from drag sweeps: converged values, fits, merges, the damping report and plot."""
