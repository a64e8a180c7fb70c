"""sweep on other processes: a ProcessPoolExecutor, and a Dask LocalCluster of two worker
processes (``client.get_executor()``), give the local sweep's result bit for bit, plants written
in Python (defined at module level, so that they pickle) included."""

from __future__ import annotations

import importlib.util
from concurrent.futures import ProcessPoolExecutor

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
