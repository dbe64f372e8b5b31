"""Pool runs and free-decay tests: studies on top of the damping and added-mass layers."""
