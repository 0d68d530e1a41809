"""Files written whole or not at all (cimp.core.files)."""

from __future__ import annotations

import os

import pytest

from cimp.core.files import write_text_atomic


def test_a_write_replaces_the_file_and_leaves_no_temporary(tmp_path):
    path = tmp_path / "r.json"
    path.write_text("old")
    write_text_atomic(path, "new")
    assert path.read_text() == "new" and [p.name for p in tmp_path.iterdir()] == ["r.json"]


def test_a_write_killed_before_the_rename_keeps_the_previous_file(tmp_path, monkeypatch):
    """The rename is the only step that touches the file: a failure before it (here the
    rename itself) leaves the previous file whole and removes the temporary one."""
    path = tmp_path / "r.json"
    path.write_text("old")

    def killed(*a):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", killed)
    with pytest.raises(KeyboardInterrupt):
        write_text_atomic(path, "new")
    assert path.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["r.json"]


def test_the_speed_benchmark_writes_its_files_whole(tmp_path, monkeypatch):
    """cimp bench speed rewrites speed.json after every stage: killed in a rewrite, the
    previous stage's file stays."""
    from cimp.bench import speed

    (tmp_path / "speed.json").write_text('{"stage": 1}')
    monkeypatch.setattr(speed, "summarize", lambda results: {})
    monkeypatch.setattr(speed, "markdown", lambda results: "")
    monkeypatch.setattr(os, "replace", lambda *a: (_ for _ in ()).throw(KeyboardInterrupt()))
    with pytest.raises(KeyboardInterrupt):
        speed._write(tmp_path, {"stage": 2})
    assert (tmp_path / "speed.json").read_text() == '{"stage": 1}'
