"""A network namespace of a test's own that holds only loopback, for tests that run servers."""

import contextlib
import os
import shutil
import signal
import subprocess
import time
from collections.abc import Iterator

import pytest


def _ip(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run(["ip", *args], capture_output=True, text=True, check=check)


@contextlib.contextmanager
def loopback_namespace(purpose: str) -> Iterator[str]:
    """A fresh network namespace with only `lo`, up; on exit every process still in it is killed
    (they are this test's: nothing else runs in a namespace it just made) and it is deleted."""
    if shutil.which("ip") is None:
        pytest.skip("ip netns unavailable: the `ip` command (iproute2) is not installed")
    name = f"dastar-{purpose}-{os.getpid()}-{time.monotonic_ns() % 10**6}"
    made = _ip("netns", "add", name, check=False)
    if made.returncode != 0:
        pytest.skip(f"ip netns unavailable: `ip netns add` failed ({made.stderr.strip()}); not falling back to the machine's address")
    try:
        _ip("netns", "exec", name, "ip", "link", "set", "lo", "up")
        links = _ip("netns", "exec", name, "ip", "-o", "link").stdout
        assert [line.split(":")[1].strip() for line in links.splitlines()] == ["lo"], links
        yield name
    finally:
        for sig in (signal.SIGTERM, signal.SIGKILL):
            pids = [int(p) for p in _ip("netns", "pids", name, check=False).stdout.split()]
            for pid in pids:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(pid, sig)
            deadline = time.monotonic() + 10
            while pids and time.monotonic() < deadline:
                pids = [int(p) for p in _ip("netns", "pids", name, check=False).stdout.split()]
                time.sleep(0.2)
        _ip("netns", "delete", name, check=False)


def in_namespace(name: str, *cmd: str) -> list[str]:
    return ["ip", "netns", "exec", name, *cmd]
