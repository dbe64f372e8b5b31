"""The strict manifest schema: every key typed, unknown keys refused at their line, stage
errors in manifest words, and `auvmodel build --schema` printed from the same table."""
from __future__ import annotations

import re

import pytest
from click.testing import CliRunner

from auvmodel.cli.main import cli
from auvmodel.pipeline.build.manifest import read_manifest, reword
from auvmodel.pipeline.build.manifest_schema import AM_MESH, COMPENSATOR, SECTIONS

from conftest import BAD, CISCREA, ciscrea_manifest_text

ciscrea_text = ciscrea_manifest_text


def mutated(tmp_path, old: str, new: str, text: str | None = None):
    """The manifest with ``old`` replaced once by ``new``; (path, 1-based line of ``new``)."""
    text = ciscrea_text() if text is None else text
    assert old in text, old
    text = text.replace(old, new, 1)
    path = tmp_path / "manifest.yaml"
    path.write_text(text)
    first = next((t for t in new.splitlines() if t.strip() and t not in old.splitlines()), None)
    line = next((i for i, t in enumerate(text.splitlines(), 1) if first and first in t), None)
    return path, line


def build(path, tmp_path):
    res = CliRunner().invoke(cli, ["build", str(path), "--outdir", str(tmp_path / "out")])
    return res.exit_code, res.stderr


def refused(tmp_path, old, new, *words, line=None, text=None):
    path, at = mutated(tmp_path, old, new, text)
    code, err = build(path, tmp_path)
    assert code == 1, err
    assert f"{path}:{line or at}:" in err, err
    for w in words:
        assert w in err, err
    assert "Traceback" not in err
    return err


def line_of(path, needle) -> int:
    return next(i for i, t in enumerate(path.read_text().splitlines(), 1) if needle in t)


def test_unknown_key_in_rigid_body_is_refused_with_a_did_you_mean(tmp_path):
    err = refused(tmp_path, "  cg: [0.0, 0.0, 0.0]", "  centre_of_gravity: [0.0, 0.0, 0.0]",
                  "unknown key 'centre_of_gravity' in rigid_body", "allowed: mass, cg,",
                  "did you mean 'cg'?")
    assert "inertia" in err and "products_sign" in err


def test_misspelt_weight_on_a_damping_source(tmp_path):
    refused(tmp_path, "cfx/surge.yaml, source: cfx, weight: 0}",
            "cfx/surge.yaml, source: cfx, weigth: 0}",
            "unknown key 'weigth' in damping[4]", "did you mean 'weight'?")


def test_unknown_gate(tmp_path):
    refused(tmp_path, "gates: {max_margin_percent: 200", "gates: {max_margin: 50",
            "unknown key 'max_margin' in gates", "did you mean 'max_margin_percent'?")


def test_compensator_without_dof_names_its_line(tmp_path):
    refused(tmp_path, "compensator: {dof: yaw, ", "compensator: {",
            "missing key 'dof' in compensator", "`dof:`")


def test_a_list_where_a_number_belongs(tmp_path):
    refused(tmp_path, "  mass: 15.643", "  mass: [15.643, 1.0]",
            "rigid_body.mass must be a finite number, not [15.643, 1.0]")


@pytest.mark.parametrize("value, shown", [(".nan", "nan"), ("heavy", "'heavy'")])
def test_nan_or_text_for_a_weight(tmp_path, value, shown):
    refused(tmp_path, "source: cfx, weight: 0}", f"source: cfx, weight: {value}}}",
            f"damping[4].weight must be a finite number, not {shown}")


def test_a_key_of_another_source_kind(tmp_path):
    refused(tmp_path, "cfx/surge.yaml, source: cfx, weight: 0}",
            "cfx/surge.yaml, source: cfx, thrust_table: t.csv}",
            "unknown key 'thrust_table' in damping[4]", "belongs to a source of kind "
            "damping[] (pool)")


def test_a_missing_required_key_is_named_at_its_parent(tmp_path):
    refused(tmp_path, "sway: {linear: 4.88, ", "sway: {",
            "missing key 'linear' in overrides.damping.sway")


def test_a_mesh_source_with_no_density_speaks_manifest_words(tmp_path):
    text = ciscrea_text().replace("fluid: {rho: 1023.0, g: 9.81}", "fluid: {g: 9.81}")
    err = refused(tmp_path, "added_mass:\n", f"added_mass:\n  - {{mesh: {BAD}/mesh-no-units.stl, "
                  "mesh_units: m}\n", "`rho:` on the source or `fluid.rho`",
                  "which a mesh source inherits", text=text)
    assert "--rho" not in err


def test_a_mesh_source_inherits_the_fluid_density(tmp_path):
    path, _ = mutated(tmp_path, "added_mass:\n", f"added_mass:\n  - {{mesh: {BAD}/x.stl}}\n")
    m = read_manifest(str(path))                        # fluid.rho is there: no refusal
    assert "rho" not in m.data["added_mass"][0] and m.data["fluid"]["rho"] == 1023.0


@pytest.mark.parametrize("old, new, said", [
    ("model: starccm-table8,", "model: starccm-table8, model_coeffs: [0.02, 0.25],",
     "compensator gives model and model_coeffs"),
    ("model: starccm-table8,", "", "compensator gives neither model nor model_coeffs"),
])
def test_compensator_model_options_in_manifest_words(tmp_path, old, new, said):
    path, _ = mutated(tmp_path, old, new)
    code, err = build(path, tmp_path)
    assert code == 1 and f"{path}:{line_of(path, 'compensator:')}:" in err, err
    assert said in err and "`model:` and `model_coeffs:`" in err
    assert "--model" not in err


def test_a_stage_error_names_the_manifest_key_and_line(tmp_path):
    path, line = mutated(tmp_path, "ciscrea_ma1.1, rho: 1025.0,",
                         "ciscrea_ma1.1, rho: 1025.0, body: 3,")
    code, err = build(path, tmp_path)
    assert code == 1 and "body 3 asked for" in err and "`body:` 1..1" in err, err
    assert f"added_mass[0] at {path}:{line}" in err and "--body" not in err


def test_a_thruster_limit_refusal_in_manifest_words(tmp_path):
    path, line = mutated(tmp_path, "target_linear: 1.8,", "target_linear: 40,")
    text = path.read_text().replace("warn_limits: true", "warn_limits: false")
    path.write_text(text)
    code, err = build(path, tmp_path)
    assert code == 1 and f"{path}:{line}:" in err, err
    assert "`target_linear:`" in err and "`range:`" in err and "`warn_limits: true`" in err
    assert "--" not in err.split(f"{path}:{line}:")[1]


def test_reword_has_no_flag_left():
    assert reword("give --rho (kg/m^3)", AM_MESH) == (
        "give `rho:` on the source or `fluid.rho`, which a mesh source inherits (kg/m^3)")
    said = reword("give exactly one of --model NAME and --model-coeffs LIN QUAD", COMPENSATOR)
    assert said == "give exactly one of `model: NAME` and `model_coeffs: [LIN, QUAD]`"


def test_schema_lists_every_section_and_key():
    res = CliRunner().invoke(cli, ["build", "--schema"])
    assert res.exit_code == 0, res.output
    out = res.stdout
    for s in SECTIONS:
        assert f"# {s.name}:" in out
        for k in s.keys:
            assert re.search(rf"^{re.escape(s.name)}\s+{k.name}\s", out, re.MULTILINE), (s.name, k.name)
    rows = [line.split() for line in out.splitlines() if line.startswith("rigid_body ")]
    assert {"mass", "cg", "inertia", "products_sign", "about", "volume", "cb"} <= {
        r[1] for r in rows}
    mass = next(line for line in out.splitlines() if re.match(r"rigid_body\s+mass\s", line))
    assert "required" in mass and "kg" in mass


def test_build_without_manifest_or_schema_is_a_usage_error():
    assert CliRunner().invoke(cli, ["build"]).exit_code == 2


def test_the_bundled_and_generated_manifests_still_read(tmp_path):
    m = read_manifest(str(CISCREA / "manifest.yaml"))
    assert m.name == "CISCREA" and m.data["plots"] is True
    assert m.data["rigid_body"]["about"] == "cg" and m.data["damping"][0]["model"] == "both"
    generated = tmp_path / "v.yaml"                 # as tests/test_cli_batch.py writes them
    generated.write_text("auvmodel_manifest: 1\nname: variant0\nfluid: {rho: 1000.0}\n"
                         "damping:\n  - {file: t.csv}\ngates: {max_margin_percent: 50}\n"
                         "plots: false\n")
    assert read_manifest(str(generated)).data["gates"] == {"max_margin_percent": 50.0}
