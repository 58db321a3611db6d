"""Shared fixtures of the Python module's tests: the module from the build tree, the CLI of the
same tree (GRANVOX_BIN) to compare with, and a helper that runs it."""
import json
import os
import re
import subprocess

import pytest

import granvox  # from <build>/python: ctest sets PYTHONPATH (tests/CMakeLists.txt)

SOURCE = os.environ.get("GRANVOX_SOURCE_DIR",
                        os.path.dirname(os.path.dirname(os.path.dirname(__file__))))


@pytest.fixture(scope="session")
def gv():
    return granvox


@pytest.fixture(scope="session")
def cli_bin():
    path = os.environ.get("GRANVOX_BIN")
    if not path or not os.path.exists(path):
        pytest.fail("GRANVOX_BIN must name the CLI of the same build (ctest sets it)")
    return path


class Cli:
    """Runs `granvox <args>`; json() parses its --json output, fails() its error message."""

    def __init__(self, path):
        self.path = path

    def run(self, *args):
        # Not with the interpreter's preloads: in the sanitizer tree the CLI carries its own
        # ASan runtime, and a second one preloaded aborts it.
        env = {k: v for k, v in os.environ.items() if k != "LD_PRELOAD"}
        return subprocess.run([self.path, *map(str, args)], capture_output=True, text=True,
                              env=env)

    def json(self, *args):
        r = self.run(*args, "--json")
        assert r.returncode == 0, r.stderr
        return json.loads(r.stdout)

    def fails(self, command, *args):
        """The CLI's message for bad input: stderr without 'granvox <command>: '."""
        r = self.run(command, *args)
        assert r.returncode == 2, (r.returncode, r.stderr)
        prefix = "granvox " + command + ": "
        line = r.stderr.strip().splitlines()[-1]
        assert line.startswith(prefix), line
        return line[len(prefix):]


def python_words(message):
    """A CLI message as the Python module words it: each option --some-name written as the keyword
    argument some_name (core/parameter_error.hpp). The rest of the message is the same."""
    return re.sub(r"--([a-z][a-z0-9-]*)", lambda m: m.group(1).replace("-", "_"), message)


def equals_json(value, reference):
    """A Python field equals the CLI's JSON value (null where Python has NaN or inf)."""
    import numpy as np
    if reference is None:
        return not np.all(np.isfinite(value))
    if isinstance(reference, list):
        return np.array_equal(np.asarray(value), np.asarray(reference, dtype=float))
    return value == reference


def same_message(python_error, cli_message):
    """The Python message is the CLI's in Python's words, and names no CLI option."""
    text = str(python_error)
    assert text == python_words(cli_message), (text, cli_message)
    assert "--" not in text, text


@pytest.fixture(scope="session")
def cli(cli_bin):
    return Cli(cli_bin)


@pytest.fixture(scope="session")
def crystals_path():
    return os.path.join(SOURCE, "data", "crystals_2015.json.gz")
