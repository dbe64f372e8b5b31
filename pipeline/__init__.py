"""Models from records: fits, merges, checks, the vehicle spec.  Never parses argv or prints.

The capability packages are stacked in layers; a module imports from its own package or a
lower layer, never sideways or up (``tests/test_layers.py`` holds the rule)::

    build        manifest, gates, build, batch                        (layer 6)
    stages       one module per command: the only code writing spec blocks (layer 5)
    control · simulation · exports     what a control engineer takes away (layer 4)
    experiments · cfd                  studies built on the layers below  (layer 3)
    damping · added_mass (bem/)        physics from records               (layer 2)
    vehicle      kinematics, rigid body, matrix checks, the 6-DOF plant    (layer 1)
    core         spec I/O, typed blocks, ownership, provenance, diff, atomic writes (layer 0)

Below all of them, ``auvmodel.parsers`` turns bytes into typed SI records; above them,
``auvmodel.cli`` turns argv into one pipeline call and an exit code.
"""

# The Python API (``pipeline/api.py``), imported on first use: ``import auvmodel.pipeline``
# stays free of numpy, so ``auvmodel --help`` stays light.
_API = ("load_vehicle", "VehicleModel", "LinearModel")


def __getattr__(name: str):
    if name in _API:
        from importlib import import_module
        return getattr(import_module("auvmodel.pipeline.api"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_API})
