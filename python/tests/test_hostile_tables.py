#!/usr/bin/python3
"""Issue 24: a device, FIFO, folder or empty file given as a table to the Python module is refused
at once with a granflow.Error naming the file and what it is; before, granflow.chute spun at full
CPU on /dev/zero (the record's checksum read it before any check). The CLI is the reference: it
refused these already. Each call is bounded by a watchdog thread, so a hang fails instead of
blocking the suite."""
import os
import pathlib
import tempfile
import threading

import pytest

import granflow

SCENES = pathlib.Path(__file__).resolve().parents[2] / "scenes"
FIG9 = SCENES / "paper-fig9.toml"
SHEAR = SCENES / "paper-fig7.toml"


def refused_within(seconds, call):
    """call() must raise a granflow.Error within `seconds`; returns the error."""
    box = {}

    def run():
        try:
            call()
            box["result"] = "returned"
        except granflow.Error as e:  # noqa: PERF203
            box["error"] = e
        except Exception as e:  # pragma: no cover - any other exception fails below
            box["other"] = e

    t = threading.Thread(target=run, daemon=True)
    t.start()
    t.join(seconds)
    assert not t.is_alive(), f"still running after {seconds} s"
    assert "error" in box, f"not a granflow.Error: {box}"
    return box["error"]


@pytest.fixture(scope="module")
def hostile_paths():
    d = tempfile.mkdtemp(prefix="granflow-hostile-")
    fifo = os.path.join(d, "fifo")
    os.mkfifo(fifo)
    empty = os.path.join(d, "empty.h5")
    open(empty, "wb").close()
    return {"/dev/zero": "is a character device", "/dev/urandom": "is a character device", fifo: "is a FIFO",
            d: "is a folder", empty: "is empty (0 bytes"}


@pytest.mark.parametrize("key", ["model.table", "model.full_table"])
def test_chute_refuses_a_device_fifo_or_folder_as_a_table_at_once(hostile_paths, key):
    extra = {"model.average": "full"} if key == "model.full_table" else {}
    for path, says in hostile_paths.items():
        e = refused_within(5, lambda: granflow.chute(FIG9, set={key: path, **extra}))
        assert says in str(e), (path, str(e))
        assert path in str(e), (path, str(e))


def test_shear_and_table_refuse_a_device_at_once(hostile_paths):
    for path, says in hostile_paths.items():
        assert says in str(refused_within(5, lambda: granflow.shear(SHEAR, set={"model.table": path}))), path
        assert says in str(refused_within(5, lambda: granflow.Table(path))), path
