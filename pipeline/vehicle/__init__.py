"""The vehicle as a body: kinematics, rigid-body terms, matrix checks, the 6-DOF plant."""
