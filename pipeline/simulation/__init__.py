"""Time-domain runs of the nonlinear model: thrust steps, schedules, waypoint missions."""
