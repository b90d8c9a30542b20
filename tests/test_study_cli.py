"""The study's command line refuses bad arguments at once, and an address with no dask scheduler in seconds.

Each case must end with exit status != 0 and one line on stderr that names the argument (or the address
and what was expected there), well before anything is computed: no traceback, no hang.
"""
from __future__ import annotations

import socket
import subprocess
import sys
import threading
import time

import pytest

from frictionlib.study import engine
from frictionlib.study.__main__ import main

TIMEOUT = 2.0           # the connect timeout the tests pass (--connect-timeout)


def _fails_with_one_line(capsys, argv, *words):
    start = time.monotonic()
    with pytest.raises(SystemExit) as info:
        main(argv)
    elapsed = time.monotonic() - start
    err = capsys.readouterr().err
    message = err if err else str(info.value.code)
    assert info.value.code not in (0, None)
    assert message.strip().count("\n") == 0, message
    for word in words:
        assert word in message, message
    return elapsed


@pytest.fixture
def silent_listener():
    """A port on 127.0.0.1 that accepts connections (the kernel's backlog) but never answers."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    yield f"tcp://127.0.0.1:{server.getsockname()[1]}"
    server.close()


@pytest.fixture
def refused_port():
    probe = socket.socket()
    probe.bind(("127.0.0.1", 0))
    port = probe.getsockname()[1]
    probe.close()                    # nothing listens there now
    return f"tcp://127.0.0.1:{port}"


@pytest.fixture
def wrong_server():
    """A listener that answers every connection with an HTTP reply and hangs up (not a dask scheduler)."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    server.settimeout(0.2)
    stop = threading.Event()

    def serve():
        while not stop.is_set():
            try:
                conn, _ = server.accept()
            except OSError:
                continue
            with conn:
                conn.sendall(b"HTTP/1.0 400 Bad Request\r\n\r\n" + b"x" * 64)

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    yield f"tcp://127.0.0.1:{server.getsockname()[1]}"
    stop.set()
    thread.join()
    server.close()


@pytest.mark.parametrize("argv, word", [
    (["--workers", "0"], "--workers"), (["--workers=-1"], "--workers"), (["--workers", "two"], "--workers"),
    (["--setups", "0"], "--setups"), (["--setups=-5"], "--setups"),
    (["--connect-timeout", "0"], "--connect-timeout"), (["--connect-timeout", "nan"], "--connect-timeout"),
])
def test_bad_counts_fail_at_once(capsys, argv, word):
    assert _fails_with_one_line(capsys, argv, word, "positive") < 5


def test_out_naming_a_file_fails_at_once(capsys, tmp_path):
    afile = tmp_path / "study.txt"
    afile.write_text("not a folder")
    for out in (afile, afile / "sub"):
        assert _fails_with_one_line(capsys, ["--out", str(out)], "--out", "is a file") < 5


def test_a_listener_that_never_answers_fails_in_seconds(capsys, silent_listener, tmp_path):
    elapsed = _fails_with_one_line(capsys, ["--scheduler", silent_listener, "--connect-timeout", str(TIMEOUT),
                                            "--out", str(tmp_path)], silent_listener, "dask scheduler", "no answer")
    assert TIMEOUT * 0.9 < elapsed < TIMEOUT + 5


def test_a_refused_port_fails_in_seconds(capsys, refused_port, tmp_path):
    elapsed = _fails_with_one_line(capsys, ["--scheduler", refused_port, "--out", str(tmp_path)],
                                   refused_port, "dask scheduler", "refused")
    assert elapsed < 3


def test_the_environment_address_is_checked_too(capsys, refused_port, monkeypatch, tmp_path):
    monkeypatch.setenv(engine.SCHEDULER_ENV, refused_port)
    _fails_with_one_line(capsys, ["--out", str(tmp_path)], refused_port, "dask scheduler")


def test_something_that_is_no_dask_scheduler_is_named(wrong_server):
    start = time.monotonic()
    with pytest.raises(engine.SchedulerUnreachable, match="dask scheduler") as info:
        engine.check_scheduler(wrong_server, TIMEOUT)
    assert wrong_server in str(info.value) and "\n" not in str(info.value)
    assert time.monotonic() - start < TIMEOUT + 3


def test_a_real_scheduler_passes_the_check():
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=0, processes=False, dashboard_address=":0") as cluster:
        start = time.monotonic()
        engine.check_scheduler(cluster.scheduler_address, TIMEOUT)
        assert time.monotonic() - start < TIMEOUT


def test_client_for_refuses_a_bad_worker_count():
    for workers in (0, -1, True, 1.5):
        with pytest.raises(ValueError, match="workers"):
            with engine.client_for(None, workers):
                pass


def test_the_command_line_itself_ends_in_seconds(silent_listener, tmp_path):
    """The real command, in its own interpreter: one line on stderr, and the interpreter exits (no thread left)."""
    start = time.monotonic()
    run = subprocess.run([sys.executable, "-m", "frictionlib.study", "--scheduler", silent_listener,
                          "--connect-timeout", str(TIMEOUT), "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode != 0
    assert run.stderr.strip().count("\n") == 0 and silent_listener in run.stderr, run.stderr
    assert time.monotonic() - start < 60           # the interpreter's start-up included
    assert not any(tmp_path.iterdir())             # nothing computed, nothing written
