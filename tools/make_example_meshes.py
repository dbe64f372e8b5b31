"""Write the example hull meshes of the README (deterministic): a prolate spheroid of
length 1 m and diameter 0.2 m as a WAMIT GDF (metres) and as an ASCII STL in millimetres,
as CAD exports often are.  Lamb's coefficients give its added mass to compare with."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def main() -> int:
    from auvmodel.pipeline.added_mass.mesh_shapes import spheroid
    sys.path.insert(0, str(ROOT / "tools"))
    from make_mesh_fixtures import gdf
    out = ROOT / "fixtures" / "meshes"
    out.mkdir(parents=True, exist_ok=True)
    s = spheroid(0.5, 0.1, 16, 16)
    gdf(out / "spheroid.gdf", s.vertices, s.faces,
        "prolate spheroid a = 0.5 m, b = 0.1 m, axis x (auvmodel example)")
    rows = ["solid spheroid"]
    for face in s.faces:
        for tri in ((face[0], face[1], face[2]), (face[0], face[2], face[3])):
            p = s.vertices[list(tri)] * 1000.0
            n = np.cross(p[1] - p[0], p[2] - p[0])
            if not np.linalg.norm(n) > 0:            # a pole quad's collapsed half
                continue
            n = n / np.linalg.norm(n)
            rows += [f"facet normal {n[0]:.9g} {n[1]:.9g} {n[2]:.9g}", "outer loop"]
            rows += [f"vertex {x:.9g} {y:.9g} {z:.9g}" for x, y, z in p]
            rows += ["endloop", "endfacet"]
    (out / "spheroid_mm.stl").write_text("\n".join(rows + ["endsolid spheroid"]) + "\n")
    (out / "README.md").write_text(
        "# Example hull meshes (written by `tools/make_example_meshes.py`)\n\n"
        "A prolate spheroid, semi-axes a = 0.5 m (along x) and b = 0.1 m, 16 × 16 panels:\n\n"
        "| File | Format | Units |\n|---|---|---|\n"
        "| `spheroid.gdf` | WAMIT low-order GDF | m (ULEN 1) |\n"
        "| `spheroid_mm.stl` | ASCII STL, the quads split in two triangles | mm: "
        "`--mesh-units mm` |\n\n"
        "Lamb's coefficients (`added-mass --primitives`, or `mesh_shapes.lamb_spheroid`) give "
        "the added mass the solver should approach.\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
