"""Shared fixtures: the repository, the CLI binary the bindings are compared with."""
import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def rwsim_bin() -> Path:
    b = Path(os.environ.get("RWSIM_BIN", REPO / "target" / "release" / "rwsim"))
    if not b.exists():
        pytest.fail(f"{b}: the CLI is not built (cargo build --release), or set RWSIM_BIN")
    return b


def cli(*args, check=True):
    """Runs the CLI in the repository; returns (stdout, stderr, exit code)."""
    p = subprocess.run(
        [str(rwsim_bin()), *map(str, args)], cwd=REPO, capture_output=True, text=True
    )
    if check and p.returncode != 0:
        raise AssertionError(f"rwsim {' '.join(map(str, args))}: exit {p.returncode}\n{p.stderr}")
    return p.stdout, p.stderr, p.returncode


def cli_json(*args):
    return json.loads(cli(*args, "--json")[0])


@pytest.fixture
def repo():
    return REPO
