"""pipeline.atomic.write_atomic: the one writer of every output file."""
import os
import stat

import pytest

from auvmodel.pipeline.core.atomic import write_atomic


def test_text_is_written_exactly_and_no_temporary_is_left(tmp_path):
    path = tmp_path / "sub" / "w.1"
    write_atomic(path, "  0.0   1   1  1.0\r\n  0.0   2   2  2.0\r\n")
    assert path.read_bytes() == b"  0.0   1   1  1.0\r\n  0.0   2   2  2.0\r\n"   # CRLF kept
    assert list(path.parent.iterdir()) == [path]


def test_a_new_file_gets_the_umask_mode_and_an_old_one_keeps_its_own(tmp_path):
    mask = os.umask(0o022)
    try:
        new = tmp_path / "new.yaml"
        write_atomic(new, "a: 1\n")
        assert stat.S_IMODE(new.stat().st_mode) == 0o644       # not mkstemp's 0600
        old = tmp_path / "old.yaml"
        old.write_text("a: 0\n")
        old.chmod(0o640)
        write_atomic(old, b"a: 2\n")
        assert stat.S_IMODE(old.stat().st_mode) == 0o640 and old.read_text() == "a: 2\n"
    finally:
        os.umask(mask)


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "spec.yaml"
    path.write_text("old\n")
    with pytest.raises(TypeError):
        write_atomic(path, 42)                  # neither str nor bytes: fails mid-write
    assert path.read_text() == "old\n" and list(tmp_path.iterdir()) == [path]


def test_a_spec_lock_is_exclusive_and_leaves_no_file(tmp_path):
    from auvmodel.parsers.errors import AuvModelError
    from auvmodel.pipeline.core.atomic import acquire_lock, lock_path, release_lock
    spec = tmp_path / "S.yaml"
    fd = acquire_lock(spec)
    assert fd is not None and lock_path(spec) == tmp_path / ".S.yaml.lock"
    with pytest.raises(AuvModelError, match="held the lock"):
        acquire_lock(spec, timeout=0.1)             # flock is per open file: a second holder
    release_lock(fd, spec)
    assert list(tmp_path.iterdir()) == []
    fd = acquire_lock(spec, timeout=0.1)            # free again
    release_lock(fd, spec)


def test_exchange_swaps_two_folders_in_one_step(tmp_path):
    from auvmodel.pipeline.core.atomic import exchange_directories
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir(), b.mkdir()
    (a / "old").write_text("1")
    (b / "new").write_text("2")
    if not exchange_directories(b, a):
        pytest.skip("renameat2(RENAME_EXCHANGE) is not available here (the build falls back)")
    assert [p.name for p in a.iterdir()] == ["new"] and [p.name for p in b.iterdir()] == ["old"]


def _light_manifest(folder, rho):
    from conftest import CISCREA
    folder.mkdir()
    p = folder / "m.yaml"
    p.write_text(f"auvmodel_manifest: 1\nname: light\nfluid: {{rho: {rho}}}\ndamping:\n"
                 f"  - {{file: {CISCREA / 'tables' / 'table7_starccm.csv'}}}\nplots: false\n")
    return p


def test_build_without_the_exchange_falls_back_and_recovers_a_cut_swap(tmp_path, monkeypatch):
    from auvmodel.pipeline.build import build as build_module, outdir
    out = tmp_path / "out"
    a, b = _light_manifest(tmp_path / "a", 1020.0), _light_manifest(tmp_path / "b", 1010.0)
    build_module.build(str(a), str(out), "test")
    monkeypatch.setattr(outdir, "exchange_directories", lambda x, y: False)
    build_module.build(str(b), str(out), "test")            # two renames
    assert "rho: 1010.0" in (out / "light.yaml").read_text()
    # a build killed between its two renames: no folder, the old set beside it, a new stage
    old = tmp_path / ".out.build-old-x"
    out.rename(old)
    (tmp_path / ".out.build-new-y").mkdir()
    outdir._recover(out)
    assert "rho: 1010.0" in (out / "light.yaml").read_text()       # wholly the old set
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a", "b", "out"]
