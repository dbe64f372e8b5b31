"""``experiment decay``: free-decay tracks and their rig → an added-mass experiment in the
spec (with its damping at model scale), compared with the spec's panel-code value."""
from __future__ import annotations

import numpy as np

from auvmodel.parsers import registry
from auvmodel.parsers.errors import AuvModelError
from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.core.ownership import put_block
from auvmodel.pipeline.experiments.decay import analyse_decay
from auvmodel.pipeline.experiments.decay_runs import analyse_runs

OWNER = "experiment"


def experiment_decay(tracks: list[str], setup_path: str, spec: dict | None, command: str,
                     source: str = "decay", ratio: float | None = None,
                     rho_full: float | None = None, select: str = "all",
                     coupling: str = "neglected", damping: str = "both") -> tuple[dict, object]:
    setup = registry.read(setup_path, families=("decay-setup",))
    if tracks:
        records = [registry.read(t, families=("track",)).track(
            setup.track_name if setup.track_name else None) for t in tracks]
    else:
        records = [None]                          # the track the setup names
    am = (spec or {}).get("added_mass") or {}
    values = None
    if coupling == "subtracted":
        values = _coupling_values(setup.dof, am, ratio, setup.path,
                                  (spec or {}).get("fluid", {}).get("rho"), setup.rho)
    runs = [analyse_decay(setup, tr, damping=damping, coupling=coupling,
                          coupling_values=values) for tr in records]
    panel = None
    if ratio is not None and am.get("matrix") is not None:
        k = DOFS.index(runs[0].dof)
        panel = float(np.array(am["matrix"])[k, k])
    analysis = analyse_runs(runs, select=select, ratio=ratio, rho_full=rho_full,
                            panel_value=panel)
    out = spec if spec is not None else specs.new_spec()
    if "added_mass" not in out:
        out = {**out, "added_mass": {"sources": {}}}
    out = put_block(out, "added_mass.experiments", source, dict(
        specs.plain(analysis.as_block()), owner=OWNER,
        note="one DOF of added mass: kept beside the matrix, compared with it, not merged "
             "into it; its damping is at model scale"), OWNER)
    specs.record_command(out, command, [])
    return out, analysis


def _coupling_values(dof: str, am: dict, ratio: float | None, path: str,
                     rho_full: float | None, rho_model: float) -> dict[str, float]:
    """The coupling terms at model scale from the spec's (full-scale) panel-code matrix."""
    from auvmodel.pipeline.experiments.decay import COUPLED
    from auvmodel.pipeline.vehicle.matrix_checks import scale
    if am.get("matrix") is None or ratio is None:
        raise AuvModelError("--coupling subtracted needs the spec's added-mass matrix and "
                            "--ratio to bring it to model scale", path,
                            hint="write the panel-code matrix with `auvmodel added-mass` first")
    model = scale(np.array(am["matrix"], float), 1.0 / ratio, rho_full, rho_model)
    out = {}
    for name in COUPLED[dof][:2]:
        i, j = int(name[1]) - 1, int(name[2]) - 1
        out[name] = float(model[i, j])
    return out
