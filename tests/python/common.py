"""Shared by the tests of tests/python: where things are, running rubble, skipping (exit 77)."""
import atexit
import os
import shutil
import subprocess
import sys

BIN = os.environ["RUBBLE_BINARY"]
SRC = os.environ["RUBBLE_SOURCE_DIR"]
FIX = os.environ["RUBBLE_FIXTURE"]
CASE = os.path.join(FIX, "case")
DB = os.path.join(FIX, "runs.sqlite")
SKIP = 77


def tmpdir(prefix):
    """A fresh temporary folder, removed when the test script exits."""
    import tempfile

    d = tempfile.mkdtemp(prefix=prefix)
    atexit.register(shutil.rmtree, d, True)
    return d


def run(*args, check=True, env=None):
    env = dict(os.environ, RUBBLE_PILE_CACHE=os.path.join(FIX, "piles"), **(env or {}))
    p = subprocess.run([BIN, *args], env=env, capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"rubble {' '.join(args)}: exit {p.returncode}\n{p.stdout}\n{p.stderr}")
    return p


def need_module(name):
    try:
        __import__(name)
    except ImportError:
        print(f"skip: python module {name} missing (Debian python3-{name}; scripts/setup.sh installs it)")
        sys.exit(SKIP)


def need_binary(name):
    path = shutil.which(name)
    if not path:
        print(f"skip: {name} not installed (Debian package; scripts/setup.sh installs it)")
        sys.exit(SKIP)
    return path


def main(tests):
    """Runs each test function, reports, exits 1 on any failure."""
    failed = 0
    for t in tests:
        try:
            t()
            print(f"ok   {t.__name__}")
        except Exception as e:  # noqa: BLE001 - report every failure, not just the first
            failed += 1
            print(f"FAIL {t.__name__}: {type(e).__name__}: {e}")
    sys.exit(1 if failed else 0)
