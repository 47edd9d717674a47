#!/usr/bin/python3
"""The package as Python users get it (issue 25 §4, §6): its version is the project's, it reads the
tables it ships (granflow/data, byte for byte the repository's tables/) unless told otherwise, a
damaged or missing copy is refused, every route reads a table through one cache, and, when the
suite runs against a pip-installed module (ctest python.pip-install), that module is the one
tested."""
import hashlib
import importlib.metadata
import os
import pathlib
import re
import shutil

import h5py
import pytest

import granflow

ROOT = pathlib.Path(__file__).resolve().parents[2]
TABLES = ROOT / "tables"
DATA = pathlib.Path(granflow.__file__).resolve().parent / "data"


def sha256(path):
    return hashlib.sha256(pathlib.Path(path).read_bytes()).hexdigest()


@pytest.fixture
def no_table_variables(monkeypatch):
    monkeypatch.delenv("GRANFLOW_TABLE", raising=False)
    monkeypatch.delenv("GRANFLOW_FULL_TABLE", raising=False)


@pytest.fixture
def data_dir():
    """granflow's data folder, set back after the test."""
    before = granflow._granflow._data_dir()
    yield lambda folder: granflow._granflow._set_data_dir(str(folder))
    granflow._granflow._set_data_dir(before)


def test_the_version_is_the_projects():
    project = re.search(r"project\(granflow VERSION ([0-9.]+)", (ROOT / "CMakeLists.txt").read_text()).group(1)
    assert granflow.__version__ == project


@pytest.mark.skipif("GRANFLOW_EXPECT_INSTALLED_IN" not in os.environ, reason="runs in ctest python.pip-install")
def test_the_installed_package_is_the_one_tested():
    venv = pathlib.Path(os.environ["GRANFLOW_EXPECT_INSTALLED_IN"]).resolve()
    for module in (granflow, granflow._granflow):
        assert venv in pathlib.Path(module.__file__).resolve().parents, module.__file__
    assert importlib.metadata.version("granflow") == granflow.__version__
    assert importlib.metadata.distribution("granflow").locate_file("granflow/data/savage1998.h5").is_file()


def test_the_package_reads_the_tables_it_ships(no_table_variables):
    for name, find in (("savage1998.h5", granflow.find_table), ("full-average.h5", granflow.find_full_table)):
        assert pathlib.Path(find()) == DATA / name
        assert sha256(DATA / name) == sha256(TABLES / name)  # the repository's, byte for byte
    record = granflow.chute(set={"chute.rel_tol": 1e-4, "model.average": "full"}).summary["record"]
    assert record["table"] == {"path": str(DATA / "savage1998.h5"), "sha256": sha256(TABLES / "savage1998.h5")}
    assert record["full_table"]["path"] == str(DATA / "full-average.h5")
    assert granflow.Table().path == str(DATA / "savage1998.h5")


def test_a_table_variable_or_path_is_read_instead(no_table_variables, monkeypatch, tmp_path):
    copy = tmp_path / "mine.h5"
    shutil.copyfile(TABLES / "savage1998.h5", copy)
    monkeypatch.setenv("GRANFLOW_TABLE", str(copy))
    assert granflow.find_table() == str(copy)
    assert granflow.shear().summary["record"]["table"]["path"] == str(copy)
    assert granflow.find_table(str(TABLES / "savage1998.h5")) == str(TABLES / "savage1998.h5")


def test_a_damaged_or_missing_package_table_is_refused(no_table_variables, data_dir, tmp_path):
    shutil.copyfile(TABLES / "savage1998.h5", tmp_path / "savage1998.h5")
    with h5py.File(tmp_path / "savage1998.h5", "r+") as f:  # a valid table, but not the shipped one
        f["A_error"][...] = f["A_error"][...] * 2
    data_dir(tmp_path)
    for call in (lambda: granflow.coefficients(20.0), lambda: granflow.shear(), lambda: granflow.Table()):
        with pytest.raises(granflow.Error) as e:
            call()
        assert e.value.kind == "BadTable" and sha256(TABLES / "savage1998.h5") in str(e.value)
    with pytest.raises(granflow.Error) as e:  # the full-average table is not there
        granflow.full_average(20.0, 1.0)
    assert e.value.kind == "BadTable" and "full-average.h5" in str(e.value) and "missing" in str(e.value)


def reseal(path):
    """Rewrites the checksum block of a table edited in place (docs/table-format.md: 512 bytes,
    "granflow-table-checksum 1", the SHA-256 of the bytes after it), as tablegen would have."""
    data = path.read_bytes()
    assert data.startswith(b"granflow-table-checksum 1\n")
    block = b"granflow-table-checksum 1\nsha256 " + hashlib.sha256(data[512:]).hexdigest().encode() + b"\n"
    path.write_bytes(block.ljust(512, b"\0") + data[512:])


def test_every_route_reads_a_table_through_one_cache(tmp_path):
    """A file rewritten with its size and time kept is the same version to the cache: every route
    then still sees the first read. Two caches would read the second file where the first has not
    (as the fresh copy `b2` shows, the difference is there to see)."""
    a, b = tmp_path / "t.h5", tmp_path / "b.h5"
    shutil.copyfile(TABLES / "savage1998.h5", a)
    shutil.copyfile(a, b)
    with h5py.File(b, "r+") as f:
        f["A_error"][...] = f["A_error"][...] * 2
    reseal(b)
    assert a.stat().st_size == b.stat().st_size
    first = granflow.Table(a).coefficients(20.0)["error"]["A"]
    stat = a.stat()
    shutil.copyfile(b, a)
    os.utime(a, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    shutil.copyfile(b, tmp_path / "b2.h5")
    assert granflow.coefficients(20.0, table=str(tmp_path / "b2.h5"))["error"]["A"] == pytest.approx(2 * first, rel=1e-12)
    assert granflow.coefficients(20.0, table=str(a))["error"]["A"] == first
    sweep = granflow.sweep(vary={"material.phi_deg": [20.0]}, set={"model.table": str(a)}, problem="coefficients")
    assert sweep["error.A"][0] == first
