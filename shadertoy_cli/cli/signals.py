"""SIGTERM and SIGHUP end the CLI as Ctrl-C does: the stack unwinds, so temporary files are
removed (``atomic_path``) and the GL worker is stopped, and the exit status is 128 + the signal.
"""

from __future__ import annotations

import contextlib
import signal
import sys
from typing import Iterator

import click

SIGNALS = (signal.SIGTERM, signal.SIGHUP)


class Signalled(BaseException):
    """A signal, raised in the main thread. Not an ``Exception``, so that no handler of errors
    takes it for one."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _raise(signum: int, frame: object) -> None:
    for sig in SIGNALS:  # cleaning up is not interrupted by a second one
        signal.signal(sig, signal.SIG_IGN)
    raise Signalled(signum)


@contextlib.contextmanager
def exit_on_signals() -> Iterator[None]:
    """Within the block, SIGTERM and SIGHUP unwind the stack; then the process exits with
    128 + the signal, after saying so on stderr."""
    previous = {sig: signal.signal(sig, _raise) for sig in SIGNALS}
    try:
        yield
    except Signalled as e:
        with contextlib.suppress(OSError):  # after SIGHUP the terminal may be gone
            click.echo(f"terminated by {signal.Signals(e.signum).name}", err=True)
        sys.exit(128 + e.signum)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
