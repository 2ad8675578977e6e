"""Shared fixtures: the repository's paths and the `dualarm` command-line tool, whose JSON output is
the Rust reference the bindings are compared with bit for bit."""

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
MODELS = REPO / "models"
SCENARIOS = REPO / "scenarios"


def _build_cli() -> Path:
    """`cargo build -p dualarm-cli` (a no-op when it is up to date); the binary's path from
    cargo's own report, so that CARGO_TARGET_DIR is honoured."""
    try:
        out = subprocess.run(
            ["cargo", "build", "--quiet", "-p", "dualarm-cli", "--message-format=json"],
            cwd=REPO,
            check=True,
            capture_output=True,
            text=True,
        )
    except (OSError, subprocess.CalledProcessError) as e:
        pytest.fail(
            f"cannot build the dualarm CLI, the Rust reference of these tests ({e}); "
            "install the Rust toolchain or set DUALARM_CLI to the binary"
        )
    for line in out.stdout.splitlines():
        message = json.loads(line)
        if message.get("reason") == "compiler-artifact" and message.get("executable"):
            if message["target"]["name"] == "dualarm":
                return Path(message["executable"])
    pytest.fail("cargo built no `dualarm` executable")


@pytest.fixture(scope="session")
def cli_path() -> Path:
    given = os.environ.get("DUALARM_CLI")
    return Path(given) if given else _build_cli()


@pytest.fixture(scope="session")
def cli(cli_path):
    """Runs `dualarm ARGS...` and returns its stdout parsed as JSON (a non-zero exit fails)."""

    def run(*args: str):
        out = subprocess.run(
            [str(cli_path), *args], cwd=REPO, capture_output=True, text=True
        )
        assert out.returncode == 0, f"dualarm {' '.join(args)}: {out.stderr}"
        return json.loads(out.stdout)

    return run


def number_list(values) -> str:
    """A comma-separated list that the CLI reads back to the same float64 values (Python's repr
    is the shortest text that round-trips)."""
    return ",".join(repr(float(v)) for v in values)
