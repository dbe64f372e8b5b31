"""Write the bad-mesh fixtures (deterministic): inverted normals, a hole, an STL without
units.  Run by `make fixtures` after the other generators."""
from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def gdf(path: Path, vertices, faces, title: str) -> None:
    rows = [title, "1.0 9.80665", "0 0", str(len(faces))]
    for face in faces:
        rows += [" ".join(f"{c:.10f}" for c in vertices[k]) for k in face]
    path.write_text("\n".join(rows) + "\n")


def main() -> int:
    from auvmodel.pipeline.added_mass.mesh_shapes import sphere
    bad = ROOT / "fixtures" / "bad"
    bad.mkdir(parents=True, exist_ok=True)
    s = sphere(0.5, 8, 12)
    gdf(bad / "mesh-inverted.gdf", s.vertices, s.faces[:, ::-1],
        "sphere r = 0.5 m with every panel's vertices reversed: normals point inwards")
    gdf(bad / "mesh-hole.gdf", s.vertices, s.faces[12:],
        "sphere r = 0.5 m without its nose cap (12 panels removed): not closed")
    (bad / "mesh-no-units.stl").write_text(
        "solid triangle\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 100 0 0\n"
        "vertex 0 100 0\nendloop\nendfacet\nendsolid triangle\n")
    (bad / "README_meshes.md").write_text(
        "# Bad meshes (written by `tools/make_mesh_fixtures.py`)\n\n"
        "| File | Defect | Expected |\n|---|---|---|\n"
        "| `mesh-inverted.gdf` | every panel's vertex order reversed | refused: normals "
        "point inwards (negative enclosed volume) |\n"
        "| `mesh-hole.gdf` | the 12 nose-cap panels removed | refused: 12 edges belong to "
        "one panel only |\n"
        "| `mesh-no-units.stl` | an STL, which carries no length unit | refused without "
        "`--mesh-units` |\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
