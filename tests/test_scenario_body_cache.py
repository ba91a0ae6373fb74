"""Body files read by scenarios: one read serves every body made from the file and the rebuilds
of a scenario; a rewritten file is read again."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
from test_mbs_common import box_body_file

from cadfem.errors import InputError
from mbs.scenario import build
from mbs.scenario.build import scenario_from_dict


def _scenario(file: Path, n: int) -> dict:
    return {"scenario": {"name": "bars"},
            "bodies": {f"bar_{i}": {"type": "flexible_ground", "file": str(file), "position_m": [0.0, i * 1.0, 0.0]}
                       for i in range(n)}}


def test_one_read_per_file_and_a_rewritten_file_is_read_again(tmp_path: Path, monkeypatch) -> None:
    src = box_body_file(tmp_path)
    file = tmp_path / "bar.fbody.h5"
    shutil.copyfile(src, file)
    reads: list[Path] = []
    real = build.load
    monkeypatch.setattr(build, "load", lambda p: reads.append(Path(p)) or real(p))
    build._bodies.clear()
    s1 = scenario_from_dict(_scenario(file, 3), tmp_path, "bars").system
    s2 = scenario_from_dict(_scenario(file, 3), tmp_path, "bars").system
    assert len(reads) == 1  # three bodies, two builds, one read
    assert s1.groups[1].body is s2.groups[3].body
    # the file is replaced (a new inode and time, as the atomic writer does): read again
    tmp = tmp_path / "new.fbody.h5"
    shutil.copyfile(src, tmp)
    os.utime(tmp, ns=(1, 1))
    os.replace(tmp, file)
    scenario_from_dict(_scenario(file, 1), tmp_path, "bars")
    assert len(reads) == 2


def test_a_missing_body_file_is_named(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="missing.fbody.h5"):
        scenario_from_dict(_scenario(tmp_path / "missing.fbody.h5", 1), tmp_path, "bars")


def _fake_pipeline(ok: bool):
    """A stand-in for the subprocess that runs ``pipeline.py ... --out DIR``: writes one body file
    into DIR (ok) or fails."""
    import subprocess

    def run(cmd, **kw):
        out = Path(cmd[cmd.index("--out") + 1])
        if ok:
            (out / "made.fbody.h5").write_bytes(b"body")
        return subprocess.CompletedProcess(cmd, 0 if ok else 1, "", "" if ok else "error: boom")
    return run


def test_making_a_body_says_so_on_stderr(tmp_path: Path, monkeypatch, capsys) -> None:
    """A body made into the cache (minutes for a long rail) is announced before and timed after;
    found in the cache, nothing is said; a failed make says no 'made' and raises naming the stage."""
    from mbs.scenario import body_files

    monkeypatch.setattr(body_files.subprocess, "run", _fake_pipeline(True))
    make = ["reduce", "rail", "--length", "0.4"]
    p = body_files.resolve_body_file("rail.fbody.h5", make, tmp_path, tmp_path / "cache", "rail body")
    err = capsys.readouterr().err
    assert p.read_bytes() == b"body"
    assert "rail body: not in the cache, made once now by `pipeline.py reduce rail --length 0.4`" in err
    assert "rail body: made in" in err
    assert body_files.resolve_body_file("rail.fbody.h5", make, tmp_path, tmp_path / "cache", "rail body") == p
    assert capsys.readouterr().err == ""
    monkeypatch.setattr(body_files.subprocess, "run", _fake_pipeline(False))
    with pytest.raises(InputError, match="boom"):
        body_files.resolve_body_file("other.fbody.h5", make, tmp_path, tmp_path / "cache", "rail body")
    err = capsys.readouterr().err
    assert "made once now" in err and "made in" not in err
