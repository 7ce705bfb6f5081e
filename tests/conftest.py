"""Shared test setup."""

import os

# One torch thread: on 2 shared cores, torch's thread pool spin-waits and runs ~20x slower under load.
os.environ.setdefault("OMP_NUM_THREADS", "1")

import pytest  # noqa: E402
import torch  # noqa: E402

torch.set_num_threads(1)


@pytest.fixture(scope="session")
def ray_local():
    """One small local Ray instance for the whole test session (2 CPUs; the machine is shared)."""
    ray = pytest.importorskip("ray", reason="Ray tests need the extra: pip install -e '.[ray]'")
    ray.init(num_cpus=2, include_dashboard=False, object_store_memory=100 * 2**20, logging_level="warning")
    try:
        yield ray
    finally:
        ray.shutdown()
