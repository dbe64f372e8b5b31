"""A dask.distributed client of a scheduler address, or an error that names the address.

``Client(address)`` on a closed port retries until its timeout and then raises a bare
``OSError``; here a ``tcp://`` address is probed first (a refused connection fails at
once) and any failure to connect becomes an ``AuvModelError`` with what to do.
"""
from __future__ import annotations

from auvmodel.parsers.errors import AuvModelError

SCHEDULER_TIMEOUT_S = 5.0       # a scheduler that does not answer within this is not there
HINT = ("start it (`dask scheduler`) or check the address, e.g. tcp://HOST:8786; without "
        "--scheduler the work runs on this machine (batch: --jobs N)")


def connect(client_class, address):
    """A dask client of ``address``, or an error naming it (a closed port, a wrong host)."""
    _probe(address)
    try:
        return client_class(address, timeout=SCHEDULER_TIMEOUT_S)
    except (OSError, TimeoutError, ValueError) as exc:
        reason = str(exc).splitlines()[0][:200] if str(exc) else type(exc).__name__
        raise AuvModelError(f"cannot reach the dask scheduler at {address!r} within "
                            f"{SCHEDULER_TIMEOUT_S:g} s ({reason})",
                            hint=HINT) from None


def _probe(address) -> None:
    """A ``tcp://HOST:PORT`` that refuses connections is refused at once (dask itself
    would retry until its timeout)."""
    import socket
    from urllib.parse import urlsplit
    if not isinstance(address, str) or not address.startswith("tcp://"):
        return
    try:
        parts = urlsplit(address)
        host, port = parts.hostname, parts.port
    except ValueError:
        host = port = None
    if not host or not port:
        raise AuvModelError(f"scheduler address {address!r} is not tcp://HOST:PORT",
                            hint="e.g. --scheduler tcp://127.0.0.1:8786")
    try:
        socket.create_connection((host, port), timeout=SCHEDULER_TIMEOUT_S).close()
    except OSError as exc:
        raise AuvModelError(f"cannot reach the dask scheduler at {address!r}: "
                            f"{exc.strerror or exc}",
                            hint=HINT) from None
