"""Worker processes that end with their driver, and a bounded wait for a Ray cluster.

A sweep's pool workers are the driver's children. If the driver is killed with SIGKILL it cannot
stop them, so every worker arms its own end when it starts (:func:`die_with_parent`, the pool's
initializer): on Linux the kernel sends it SIGKILL when the driver dies (``prctl(PR_SET_PDEATHSIG)``);
where that call does not exist, a daemon thread polls the parent process id once a second.
"""

from __future__ import annotations

import ctypes
import os
import signal
import socket
import sys
import threading
import time
from collections.abc import Callable
from typing import Any

from dynamics.errors import ConfigError

#: prctl option: signal delivered to this process when its parent dies (linux/prctl.h)
PR_SET_PDEATHSIG = 1
#: how often the fallback watchdog looks at the parent process id [s]
WATCHDOG_PERIOD_S = 1.0
#: longest wait for a TCP connection to a Ray address [s]
RAY_PROBE_TIMEOUT_S = 5.0
#: longest wait for ``ray.init`` to connect to a given cluster [s] (probe + init stay below 30 s)
RAY_INIT_TIMEOUT_S = 20.0


def _arm_parent_death_signal() -> bool:
    """Ask the kernel for SIGKILL when the parent dies; False where prctl is not available."""
    if not sys.platform.startswith("linux"):
        return False
    prctl = getattr(ctypes.CDLL(None, use_errno=True), "prctl", None)
    return prctl is not None and prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0


def watch_parent(parent_pid: int, period_s: float = WATCHDOG_PERIOD_S) -> None:
    """End this process (exit code 1) as soon as its parent is no longer ``parent_pid``."""
    while os.getppid() == parent_pid:
        time.sleep(period_s)
    os._exit(1)


def die_with_parent(parent_pid: int) -> None:
    """Pool initializer: end this worker when the driver ``parent_pid`` ends, even by SIGKILL."""
    if not _arm_parent_death_signal():
        threading.Thread(target=watch_parent, args=(parent_pid,), daemon=True, name="parent-watchdog").start()
    if os.getppid() != parent_pid:  # the driver died before the signal was armed
        os._exit(1)


def probe_address(address: str) -> None:
    """Refuse, within :data:`RAY_PROBE_TIMEOUT_S`, a ``HOST:PORT`` (or ``ray://HOST:PORT``) Ray address
    that accepts no TCP connection. ``auto`` and addresses without a port are left to Ray."""
    host, sep, port_text = address.removeprefix("ray://").rpartition(":")
    if not sep or not port_text.isdigit():
        return
    port = int(port_text)
    if not 0 < port < 65536:
        raise ConfigError("address", f"{address!r}: port {port} is outside 1…65535")
    try:
        with socket.create_connection((host.strip("[]"), port), timeout=RAY_PROBE_TIMEOUT_S):
            pass
    except OSError as err:
        raise ConfigError("address", f"cannot reach a Ray cluster at {address!r}: {err.strerror or err}") from None


def call_with_deadline(fn: Callable[[], Any], timeout_s: float, what: str) -> Any:
    """``fn()`` in a daemon thread; ConfigError naming ``what`` if it has not returned within
    ``timeout_s`` (the thread is abandoned) or if it raised."""
    outcome: dict[str, Any] = {}

    def target() -> None:
        try:
            outcome["value"] = fn()
        except BaseException as err:  # noqa: BLE001 - reported below as one line
            outcome["error"] = err

    thread = threading.Thread(target=target, daemon=True, name="deadline")
    thread.start()
    thread.join(timeout_s)
    if thread.is_alive():
        raise ConfigError("address", f"{what} did not answer within {timeout_s:g} s")
    if "error" in outcome:
        err = outcome["error"]
        first = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise ConfigError("address", f"{what}: {first}")
    return outcome.get("value")
