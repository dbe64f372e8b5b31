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
