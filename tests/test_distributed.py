"""sweep on other processes: a ProcessPoolExecutor, and a Dask LocalCluster of two worker
processes (``client.get_executor()``), give the local sweep's result bit for bit, plants written
in Python (defined at module level, so that they pickle) included."""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pytest

import dsmc

PAPER = dsmc.InvertedPendulum.paper()
SINE = dsmc.Sine.paper()
X0 = (0.5, -1.0)


class Lengthened:
    """A pendulum written in Python: the paper's model, the motion of one 20 % longer."""

    actual = dsmc.InvertedPendulum(half_length=0.6)

    def model(self, t, x):
        return PAPER.model(t, x)

    def acceleration(self, t, x, u):
        return self.actual.acceleration(t, x, u)


def grid():
    """A tiny grid (CI time): 3 controllers, 4 built-in pendulums and one written in Python,
    under measurement noise (the runs on plant j draw theirs from seed + j, wherever j runs)."""
    controllers = [dsmc.Controller(), dsmc.SuperTwisting(), dsmc.Pid()]
    plants = [dsmc.InvertedPendulum(cart_mass=m, half_length=h) for m, h in ((0.8, 0.5), (1.2, 0.4), (1.0, 0.6), (1.1, 0.55))]
    return controllers, [*plants[:2], Lengthened(), *plants[2:]]


def swept(**kw):
    controllers, plants = grid()
    noise = dsmc.MeasurementNoise(x1=1e-4, x2=1e-3, seed=11)
    return dsmc.sweep(controllers, plants, SINE, X0, horizon=1.0, dt=1e-3, mode="sampled", noise=noise, after=0.5, **kw)


def test_a_process_pool_gives_the_local_result_bit_for_bit():
    local = swept()
    assert local.completed.all()
    with ProcessPoolExecutor(2) as executor:
        for chunks in (None, 2, 5):
            assert swept(executor=executor, chunks=chunks) == local, chunks


@pytest.mark.skipif(importlib.util.find_spec("distributed") is None, reason="dask.distributed is not installed")
def test_a_dask_local_cluster_gives_the_local_result_bit_for_bit():
    from distributed import Client, LocalCluster

    local = swept()
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    with cluster, Client(cluster) as client:
        executor = client.get_executor()
        for chunks in (None, 3):
            assert swept(executor=executor, chunks=chunks) == local, chunks


@pytest.mark.skipif(importlib.util.find_spec("distributed") is None, reason="dask.distributed is not installed")
def test_the_documented_campaign_runs_on_a_local_cluster(tmp_path):
    """docs/studies.md's million-run example as written, on a LocalCluster and 4 x 40 runs."""
    studies = (Path(__file__).resolve().parent.parent / "docs" / "studies.md").read_text()
    section = studies.split("### A million-run campaign on a Dask cluster\n", 1)[1]
    code = re.findall(r"```py\n(.*?)```", section, flags=re.S)[0]
    small = {
        'Client("tcp://scheduler:8786")': "Client(LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None))",
        "runs=250_000": "runs=40",
        "chunks=2_000": "chunks=8",
    }
    for old, new in small.items():
        assert old in code, old
        code = code.replace(old, new)
    script = tmp_path / "campaign.py"  # a file, not -c: the workers' processes import __main__
    script.write_text(f"if __name__ == '__main__':\n    exec({code!r})\n")
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, check=True, timeout=300)
    shares = re.search(r"share within 0.02 rad after 2 s: \[(.*)\]", out.stdout).group(1).split()
    assert len(shares) == 4 and all(0.0 <= float(s) <= 1.0 for s in shares)
    assert "160/160" in out.stdout
