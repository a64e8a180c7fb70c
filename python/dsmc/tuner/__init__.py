"""``python -m dsmc tuner``: a local web page that re-simulates as you move a slider.

The page (``static/``, shipped in the package, no network needed) has a control for each of
``dsmc.tuner.settings.SETTINGS``, plots x1 against the reference, e, u with its limit, sigma and
chi^ of the run, its metrics, and a baseline (the start, or a pinned setting); buttons run
``dsmc.design`` and ``dsmc.tune`` and export the setting as Python, Rust or C. The server
(``dsmc.tuner.server``, the standard library's ``http.server``) listens on 127.0.0.1 and serves
loopback clients only unless ``--host`` names another address.

>>> from dsmc.tuner import api, plants, settings
>>> study = plants.resolve("paper")
>>> answer = api.run(study, settings.build(study, {}))
>>> answer["samples"], round(answer["metrics"]["max_after"], 4)
(10001, 0.0011)
"""

from __future__ import annotations

import argparse
import ipaddress
import sys
import threading
import warnings
import webbrowser

from dsmc.errors import DsmcError
from dsmc.tuner.plants import resolve
from dsmc.tuner.server import TunerServer, is_loopback

__all__ = ["HELP", "DESCRIPTION", "add_arguments", "main", "serve"]

HELP = "a local web page that re-simulates as you move a slider: poles, T, adaptation, sensors, export as code"

DESCRIPTION = """\
Starts the tuner: a web server on this machine and a page in your browser with a control
for each setting (poles, T, boundary layer, adaptation, output limit, sample time, sensors,
noise, disturbance), live plots of the run and its metrics, dsmc.design and dsmc.tune
buttons, and an export of the setting as Python, Rust or C. It serves this machine only
unless --host says otherwise. Ctrl-C stops it. docs/tuner.md describes it."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The tuner's options: --plant, --host, --port, --no-browser."""
    parser.add_argument(
        "--plant", default="paper", metavar="paper|motor|arm|PATH.py:NAME",
        help="the plant: the paper's pendulum, the DC motor of docs/tuning.md, the two-link arm of "
        "python -m dsmc arm (each setting on both joints), or NAME in the file PATH.py "
        "(a dsmc.model_from plant, any object with model and acceleration, or a class of them)",
    )
    parser.add_argument(
        "--host", default="127.0.0.1",
        help="the address to listen on; another than the loopback also serves other hosts, who can then run "
        "simulations on this machine",
    )
    parser.add_argument("--port", type=int, default=8765, help="the port; 0 picks a free one")
    parser.add_argument("--no-browser", action="store_true", help="print the address only, do not open a browser")


def serve(plant: str = "paper", host: str = "127.0.0.1", port: int = 8765, *, browser: bool = True) -> int:
    """Runs the tuner for ``plant`` until Ctrl-C; prints the page's address first. Returns 0."""
    study = resolve(plant)
    # The page shows the share at the output limit beside every run; the warning simulate gives a
    # script would only repeat it on the server's terminal for each request.
    warnings.filterwarnings("ignore", message="u sat at the output limit", category=UserWarning)
    remote = not (host == "localhost" or (_is_address(host) and is_loopback(host)))
    try:
        server = TunerServer(study, host, port, allow_remote=remote)
    except OSError as error:  # the port is taken, or the address is not this machine's
        raise DsmcError(f"cannot listen on {host} port {port}: {error.strerror or error}") from error
    print(f"dsmc tuner ({study.spec}) at {server.url}  (Ctrl-C stops it)", flush=True)
    if remote:
        print(f"dsmc tuner: listening on {host}: other hosts can reach it and run simulations here", file=sys.stderr)
    if browser:
        threading.Thread(target=webbrowser.open, args=(server.url,), daemon=True).start()
    try:
        server.serve_forever(poll_interval=0.2)
    except KeyboardInterrupt:
        print("dsmc tuner: stopped", file=sys.stderr)
    finally:
        server.stop_tuning()
        server.server_close()
    return 0


def _is_address(host: str) -> bool:
    try:
        ipaddress.ip_address(host)
    except ValueError:
        return False
    return True


def main(args: argparse.Namespace) -> int:
    """``python -m dsmc tuner`` with the parsed ``args``; the exit status."""
    if not 0 <= args.port <= 65535:
        raise ValueError(f"--port must lie in [0, 65535], not {args.port}")
    return serve(args.plant, args.host, args.port, browser=not args.no_browser)
