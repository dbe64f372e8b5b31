"""What a controller is designed against: the compensator and the linear models."""
