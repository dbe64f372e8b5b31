"""The three folders install under one import name, in a normal and an editable install."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

import auvmodel.cli
import auvmodel.parsers
import auvmodel.pipeline

from conftest import ROOT

PACKAGES = ("cli", "pipeline", "parsers")


def test_this_session_runs_from_the_source_folders():
    # `make test` installs the project editable: the modules are the repository's files
    for name, mod in zip(PACKAGES, (auvmodel.cli, auvmodel.pipeline, auvmodel.parsers)):
        assert Path(mod.__file__).resolve().parent == ROOT / name


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    src = tmp_path_factory.mktemp("src")
    for item in ("pyproject.toml", "README.md", *PACKAGES):
        (shutil.copytree if (ROOT / item).is_dir() else shutil.copy)(ROOT / item, src / item)
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps",
                    "--no-build-isolation", "-w", str(out), str(src)], check=True,
                   capture_output=True)
    return next(out.glob("auvmodel-*.whl"))


@pytest.mark.slow
def test_wheel_holds_only_the_auvmodel_packages(wheel):
    names = zipfile.ZipFile(wheel).namelist()
    tops = {n.split("/")[0] for n in names if not n.split("/")[0].endswith(".dist-info")}
    assert tops == {"auvmodel"}
    for pkg in PACKAGES:
        assert f"auvmodel/{pkg}/__init__.py" in names
    assert not any(n.startswith(("auvmodel/fixtures", "auvmodel/tests")) for n in names)
    entry = next(n for n in names if n.endswith("entry_points.txt"))
    assert "auvmodel = auvmodel.cli.main:main" in zipfile.ZipFile(wheel).read(entry).decode()


@pytest.mark.slow
def test_normal_install_imports_and_runs(wheel, tmp_path):
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                    "--target", str(target), str(wheel)], check=True, capture_output=True)
    env = dict(os.environ, PYTHONPATH=str(target))
    code = ("import auvmodel.cli, auvmodel.pipeline, auvmodel.parsers.registry as r; "
            "print(auvmodel.parsers.__file__); print(len(r.formats()))")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env,
                         capture_output=True, text=True, check=True)
    path, n = out.stdout.split()
    assert Path(path).resolve().is_relative_to(target.resolve()) and int(n) >= 10
    ver = subprocess.run([sys.executable, "-m", "auvmodel.cli", "--version"], cwd=tmp_path,
                         env=env, capture_output=True, text=True)
    assert ver.returncode == 0 and "auvmodel, version 0.1.0" in ver.stdout
