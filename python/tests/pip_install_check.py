#!/usr/bin/python3
"""ctest python.pip-install (issue 25 §6): the package as a Python user installs it. In a temporary
folder: a fresh venv (--system-site-packages: numpy, scipy and pytest are Debian's), then, from the
repository's root, exactly

    pip install --no-build-isolation ./python

which configures the project for the module alone, builds granflow_python and installs the package
with its tables; then the whole pytest suite (python/tests) against the installed module, run from
the temporary folder so that neither the build tree nor the source's granflow/ can be imported.
Prints the time of each step.

    pip_install_check.py REPOSITORY_ROOT BUILD_DIR

BUILD_DIR is the normal build (its bin/granflow is the command line the tests compare with); the
pip build's own CMake folder and setuptools' build and metadata go to the temporary folder too
(GRANFLOW_CMAKE_BUILD_DIR, DIST_EXTRA_CONFIG), so the source tree is left as it was.
"""
import os
import pathlib
import subprocess
import sys
import tempfile
import time


def step(name, command, **kw):
    t0 = time.monotonic()
    print(f"pip-install: {name}: {' '.join(map(str, command))}", flush=True)
    subprocess.run([str(c) for c in command], check=True, **kw)
    print(f"pip-install: {name} took {time.monotonic() - t0:.1f} s", flush=True)


def main():
    root, build = (pathlib.Path(a).resolve() for a in sys.argv[1:3])
    start = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="granflow-pip-") as tmp:
        tmp = pathlib.Path(tmp)
        venv = tmp / "venv"
        python = venv / "bin" / "python"
        # setuptools' build/ and egg-info out of the source tree, and off the tests' sys.path (the
        # egg-info's metadata would stand in for the installed distribution's)
        (tmp / "egg").mkdir()
        config = tmp / "setuptools.cfg"
        config.write_text(f"[build]\nbuild_base = {tmp / 'build'}\n[egg_info]\negg_base = {tmp / 'egg'}\n")
        run = tmp / "run"  # the tests' working folder: nothing importable in it
        run.mkdir()
        env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "GRANFLOW_TABLE", "GRANFLOW_FULL_TABLE")}
        env.update(GRANFLOW_CMAKE_BUILD_DIR=str(tmp / "cmake"), DIST_EXTRA_CONFIG=str(config),
                   PIP_DISABLE_PIP_VERSION_CHECK="1")
        step("venv", [sys.executable, "-m", "venv", "--system-site-packages", venv], env=env)
        step("pip install", [python, "-m", "pip", "install", "--no-build-isolation", "./python"], cwd=root, env=env)
        # The installed module, not the build tree's or the source's: the tests check it again
        # (test_the_installed_package_is_the_one_tested).
        env.update(GRANFLOW_BUILD_DIR=str(build), GRANFLOW_EXPECT_INSTALLED_IN=str(venv))
        step("pytest", [python, "-m", "pytest", "-q", "-p", "no:cacheprovider", f"--rootdir={root / 'python' / 'tests'}",
                        "-rs", root / "python" / "tests"], cwd=run, env=env)
    print(f"pip-install: passed in {time.monotonic() - start:.1f} s", flush=True)


if __name__ == "__main__":
    main()
