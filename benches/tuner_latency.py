"""The tuner's latency (issue 26): how long /api/run takes for the paper's study, measured from a
client on the loopback, with a release build of dsmc:

    python3 -m venv /tmp/tunervenv && /tmp/tunervenv/bin/pip install .
    /tmp/tunervenv/bin/python benches/tuner_latency.py

Rows, each the median and the 90th percentile over --repeats requests (after two to warm up):

- ``simulate``: dsmc.simulate of the study alone (what the server calls), no HTTP;
- ``/api/run``: the full-resolution answer with no parameters (10,001 samples of t, x1, x1d, u, e,
  sigma, chi^ as JSON, about 1.3 MB), as a test or a script would fetch it;
- ``/api/run?...&points=2000``: what the page asks on each slider move, with T changed each time
  (so no two requests are the same run).

The page's own figure, from the change to the redrawn plots, is printed by
tests/test_tuner_browser.py ("redrawn N ms after the last change").
"""

from __future__ import annotations

import argparse
import statistics
import threading
import time
import urllib.request

import dsmc
from dsmc.tuner import plants
from dsmc.tuner.server import TunerServer


def _stats(seconds: list[float]) -> str:
    ms = sorted(1e3 * s for s in seconds)
    return f"median {statistics.median(ms):6.1f} ms, p90 {ms[int(0.9 * (len(ms) - 1))]:6.1f} ms"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=50)
    args = parser.parse_args()
    server = TunerServer(plants.resolve("paper"), "127.0.0.1", 0)
    threading.Thread(target=server.serve_forever, daemon=True).start()

    def timed(call) -> list[float]:
        out = []
        for i in range(args.repeats + 2):
            start = time.perf_counter()
            call(i)
            if i >= 2:
                out.append(time.perf_counter() - start)
        return out

    def fetch(path: str) -> bytes:
        with urllib.request.urlopen(server.url.rstrip("/") + path) as response:
            return response.read()

    study = (dsmc.Controller.paper(), dsmc.InvertedPendulum.paper(), dsmc.Sine.paper(), [0.5, -1.0])
    rows = {
        "simulate": timed(lambda i: dsmc.simulate(*study, horizon=10.0, dt=1e-3, mode="sampled")),
        "/api/run": timed(lambda i: fetch("/api/run")),
        "/api/run?terminal_time=...&points=2000": timed(
            lambda i: fetch(f"/api/run?terminal_time={0.5 + 0.01 * i}&points=2000")),
    }
    size = len(fetch("/api/run"))
    print(f"dsmc {dsmc.__version__}, {args.repeats} requests each; the full answer is {size / 1e6:.2f} MB")
    for name, seconds in rows.items():
        print(f"{name:40s} {_stats(seconds)}")
    server.shutdown()
    server.server_close()


if __name__ == "__main__":
    main()
