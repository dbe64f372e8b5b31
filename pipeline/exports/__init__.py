"""Exports of the spec to simulators (gz-sim, UUV Simulator) and files (MSS MAT, JSON).

``KINDS`` is the one table of export kinds: the CLI's choices, the manifest's ``exports``
and the dispatcher all read it.  It imports nothing heavy, so ``--help`` stays light.
"""
from __future__ import annotations

# kind → (module, function, what it writes)
KINDS: dict[str, tuple[str, str, str]] = {
    "gz-sim": ("auvmodel.pipeline.exports.gz_sim", "export_gz",
               "gz-sim SDF model with the Hydrodynamics system plugin"),
    "uuv": ("auvmodel.pipeline.exports.uuv", "export_uuv",
            "UUV Simulator underwater-object plugin block and params.yaml"),
    "mss-mat": ("auvmodel.pipeline.exports.mss", "export_mss",
                "MSS-style MAT file with a vessel struct (scipy.io.savemat)"),
    "json": ("auvmodel.pipeline.exports.common", "export_json",
             "the Fossen model as JSON, every number with its unit"),
}
