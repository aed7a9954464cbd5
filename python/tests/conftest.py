"""Shared fixtures: the repository root, and a `cutsim eval` run of the command line over the
shipped objects to compare the bindings' rows with (the folder in CUTSIM_CLI_RESULTS when CI has
just written one with the default settings, else a run made here)."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def cli_binary():
    """The release binary of this checkout, built when missing."""
    binary = ROOT / "target" / "release" / "cutsim"
    if not binary.exists():
        subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=ROOT, check=True)
    return binary


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def cli_results(tmp_path_factory):
    """A folder with metrics.json and metrics.csv of `cutsim eval objects/*.obj`, run from the root."""
    given = os.environ.get("CUTSIM_CLI_RESULTS")
    if given:
        return pathlib.Path(given)
    out = tmp_path_factory.mktemp("cli")
    objects = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "objects").glob("*.obj"))
    subprocess.run([cli_binary(), "eval", *objects, "--out", out, "--quiet"], cwd=ROOT, check=True)
    return out


@pytest.fixture
def at_root(monkeypatch):
    """Relative paths as the command line was given them."""
    monkeypatch.chdir(ROOT)
    return ROOT
