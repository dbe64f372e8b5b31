"""Added mass: panel-code and MCC matrices, primitives, meshes and their checks."""
