"""CFD study tools: set-up numbers, mesh studies, validation, PMM runs, design sweeps."""
