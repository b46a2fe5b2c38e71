"""Run a viewer: bind (127.0.0.1 unless told otherwise), build the scene, print the URL, serve
until Ctrl-C or SIGTERM."""

from __future__ import annotations

import signal
import sys
import time

#: Default address: this machine only. A viewer serves the files it shows; binding to other
#: interfaces is the user's explicit choice (--host 0.0.0.0).
DEFAULT_HOST, DEFAULT_PORT = "127.0.0.1", 8080


def serve(build, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, stop_after_s: float | None = None) -> int:
    """build(server) adds the scene and the GUI. stop_after_s: serve that long, then return
    (for scripts; None: until interrupted)."""
    import viser

    t0 = time.perf_counter()
    server = viser.ViserServer(host=host, port=port, verbose=False)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))  # a clean stop: the server's threads end
    try:
        build(server)
        print(f"coto view: http://{host}:{server.get_port()} (ready in {time.perf_counter() - t0:.1f} s; Ctrl-C to stop)",
              flush=True)
        end = None if stop_after_s is None else time.monotonic() + stop_after_s
        while end is None or time.monotonic() < end:
            time.sleep(0.2)
    except KeyboardInterrupt:
        pass
    finally:
        server.stop()
    return 0
