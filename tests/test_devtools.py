"""The guard that tests write nothing into the tree."""
import os
import subprocess

from conftest import tree_changes, tree_snapshot


def _repo(tmp_path):
    subprocess.run(["git", "init", "-q", str(tmp_path)], check=True)
    (tmp_path / "a.txt").write_text("a\n")
    (tmp_path / "b.txt").write_text("b\n")
    subprocess.run(["git", "-C", str(tmp_path), "add", "a.txt", "b.txt"], check=True)
    return tmp_path


def test_snapshot_sees_bytes_mtime_and_removal(tmp_path):
    repo = _repo(tmp_path)
    (repo / "untracked.txt").write_text("x\n")
    before = tree_snapshot(repo)
    assert set(before) == {"a.txt", "b.txt"}
    assert tree_changes(repo, before) == []
    (repo / "untracked.txt").write_text("changed\n")      # untracked files are not guarded
    assert tree_changes(repo, before) == []
    st = (repo / "a.txt").stat()
    os.utime(repo / "a.txt", ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))
    (repo / "b.txt").unlink()
    assert tree_changes(repo, before) == [("a.txt", "modification time changed"), ("b.txt", "removed")]
    (repo / "a.txt").write_text("A\n")
    assert tree_changes(repo, before)[0] == ("a.txt", "bytes changed")
