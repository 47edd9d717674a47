#!/usr/bin/python3
"""The README's commands run as printed (issue 25 §7: docs stay true). Every shell line of its "A
first program" section is run from the repository's root (outputs sent to a temporary folder)
and must exit 0; the verify verdict and the figure list it quotes are what the tools print."""
import json
import os
import pathlib
import re
import subprocess
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text()
BUILD = pathlib.Path(os.environ.get("GRANFLOW_BUILD_DIR", ROOT / "build"))


def section(title):
    start = README.index(title)
    end = README.find("\n## ", start + 1)
    return README[start:end if end >= 0 else None]


def shell_lines(text):
    """The lines of the ```sh blocks of `text`."""
    return [line for block in re.findall(r"```sh\n(.*?)```", text, re.S) for line in block.splitlines() if line.strip()]


def run(line, out):
    # The README's paths are relative to the root and its build; outputs go to `out`.
    line = line.replace("build/", f"{BUILD}/") if not line.startswith("PYTHONPATH=build") else line.replace(
        "PYTHONPATH=build/python", f"PYTHONPATH={BUILD}/python")
    line = re.sub(r"--out \S+", f"--out {out}", line)
    if " chute " in line and "--out" not in line:
        line += f" --no-plot --out {out}"
    return subprocess.run(line, shell=True, cwd=ROOT, capture_output=True, text=True, timeout=120)


def test_every_command_of_the_first_program_runs():
    lines = shell_lines(section("## A first program"))
    assert len(lines) == 5, lines
    with tempfile.TemporaryDirectory() as out:
        for line in lines:
            r = run(line, out)
            assert r.returncode == 0, (line, r.stdout[-2000:], r.stderr[-2000:])
            if "coefficients --phi 20" in line:  # the paper's Fig. 4 value at 20 deg
                assert abs(json.loads(r.stdout)["A"] - 0.0783444) < 5e-8, r.stdout


def test_the_quoted_verdict_and_figure_list_are_what_the_tools_print():
    quoted = section("## Set-up: two commands")
    verdict = next(line for line in quoted.splitlines() if line.startswith("verify: "))
    r = subprocess.run([str(BUILD / "bin" / "tablegen"), "verify", "tables/savage1998.h5", "--rows", "3"], cwd=ROOT,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert verdict in r.stdout.splitlines(), (verdict, r.stdout[-500:])
    # The figure lines quoted, first and last, are those `granflow figures` prints, and the
    # parenthesis between them names the others it makes.
    quoted_lines = [line.replace("granflow-out/figures/", "") for line in quoted.splitlines() if line.startswith("  Figure ")]
    with tempfile.TemporaryDirectory() as out:
        made = subprocess.run([str(BUILD / "bin" / "granflow"), "figures", "--no-plot", "--out", out], cwd=ROOT,
                              capture_output=True, text=True, timeout=300)
        assert made.returncode == 0, made.stdout + made.stderr
        printed = [line.replace(out + "/", "") for line in made.stdout.splitlines() if line.startswith("  Figure ")]
    numbers = [int(re.match(r"  Figure +(\d+)", line).group(1)) for line in printed]
    assert numbers == [4, 5, 6, 7, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19], numbers
    # --no-plot prints the data file where the PNG would be: the quoted lines name the same CSVs.
    def csv(line):
        return re.search(r"(fig\d+\S*\.csv)", line).group(1)
    assert [csv(line) for line in quoted_lines] == [csv(printed[0]), csv(printed[-1])], (quoted_lines, printed)
