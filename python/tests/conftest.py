"""Shared fixtures: the repository, the CLI binary (to compare with), the bundled scenarios."""

import json
import os
import pathlib
import subprocess

import pytest

import stratotether as st

REPO = pathlib.Path(__file__).resolve().parents[2]
# The scenarios' relative paths resolve as the CLI's: every test runs in the repository.
os.chdir(REPO)


def cli_binary() -> pathlib.Path:
    """The command line built from the same sources (`cargo build --release`)."""
    path = pathlib.Path(os.environ.get("STRATOTETHER_BIN", REPO / "target" / "release" / "stratotether"))
    if not path.exists():
        raise RuntimeError(f"{path}: build the command line first (cargo build --release) or set STRATOTETHER_BIN")
    return path


def run_cli(*args, check=True):
    """Runs the CLI in the repository with `--quiet --format json`; (exit code, JSON or None, stderr)."""
    done = subprocess.run(
        [str(cli_binary()), "--quiet", "--format", "json", *map(str, args)],
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    if check and done.returncode not in (0, 1):
        raise AssertionError(f"{args}: exit {done.returncode}: {done.stderr}")
    out = json.loads(done.stdout) if done.stdout.strip() else None
    return done.returncode, out, done.stderr


@pytest.fixture
def sigint_raises():
    """Ctrl-C raises KeyboardInterrupt during the test, as in an interactive session, whatever the
    test runner inherited: a shell's background job (`cmd &`, as CI runners may start it) has
    SIGINT ignored, and Python then installs no handler of its own."""
    import signal

    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


@pytest.fixture(scope="session")
def t1():
    return st.Scenario.load("scenarios/t1.toml")


@pytest.fixture(scope="session")
def t1_replay(t1):
    return t1.replay()


@pytest.fixture(scope="session")
def t1_replay_cli(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli")
    _, report, _ = run_cli("replay", "scenarios/t1.toml", "-o", out / "t1.mcap")
    return report
