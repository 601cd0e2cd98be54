"""``tractive app``: serve the interactive app on this machine."""

from __future__ import annotations

import typer

from ._app import app, note

#: How long Streamlit gets to stop after SIGTERM before it is killed [s].
STOP_GRACE_S = 10.0


@app.command("app")
def app_command(
    port: int = typer.Option(8501, "--port", help="TCP port to listen on."),
    host: str = typer.Option(
        "127.0.0.1", "--host", help="Address to listen on (default: this machine only)."
    ),
) -> None:
    """Serve the interactive app (sliders for the lecture's studies) at http://HOST:PORT."""
    from ..app import streamlit_command
    from ..errors import InputError

    if not host.strip() or any(c.isspace() for c in host):
        raise InputError(f"--host {host!r}: expected an address such as 127.0.0.1 or 0.0.0.0")
    command = streamlit_command(host, port)
    note(f"tractive app at http://{host}:{port} (Ctrl-C stops it)")
    code = serve(command)
    if code != 0:  # e.g. the port is taken: Streamlit has said why, above
        note(f"error: the app's server (Streamlit) stopped with exit status {code}")
    raise typer.Exit(code)


def serve(command: list[str]) -> int:
    """Run the server *command* until it ends, or until this process is told to stop.

    SIGTERM, SIGHUP or Ctrl-C (SIGINT) stop the server too: it is sent SIGTERM, given
    :data:`STOP_GRACE_S` to shut down, then killed, and waited for, so that no server process is
    left behind when ``tractive app`` is stopped.

    Returns
    -------
    int
        The server's exit status (0 when it was stopped by a signal; 128 + N when the server
        died of signal N, as a shell gives it).
    """
    import signal
    import subprocess
    import time

    stopping = False

    def stop(signum, frame) -> None:
        nonlocal stopping
        stopping = True
        if proc.poll() is None:
            proc.send_signal(signal.SIGTERM)

    proc = subprocess.Popen(command)
    previous = {sig: signal.signal(sig, stop)
                for sig in (signal.SIGTERM, signal.SIGHUP, signal.SIGINT)}
    try:
        deadline = None
        while True:
            try:
                code = proc.wait(timeout=0.2)
                break
            except subprocess.TimeoutExpired:
                if not stopping:
                    continue
                if deadline is None:
                    deadline = time.monotonic() + STOP_GRACE_S
                elif time.monotonic() > deadline:  # did not stop in time after SIGTERM
                    proc.kill()
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if proc.poll() is None:  # an unexpected error here: never leave the server running
            proc.kill()
            proc.wait()
    if stopping:
        return 0
    return code if code >= 0 else 128 - code  # Popen gives -N for "killed by signal N"
