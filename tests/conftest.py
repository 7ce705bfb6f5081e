"""Shared test setup."""

from simplan.startup import apply_thread_policy

# One thread per pool (the CLI's and the scripts' policy): on 2 shared cores, torch's and OpenBLAS's
# pools spin-wait and run ~20x slower under load.
apply_thread_policy()

import pytest  # noqa: E402


@pytest.fixture(scope="session")
def ray_local():
    """One small local Ray instance for the whole test session (2 CPUs; the machine is shared)."""
    ray = pytest.importorskip("ray", reason="Ray tests need the extra: pip install -e '.[ray]'")
    ray.init(num_cpus=2, include_dashboard=False, object_store_memory=100 * 2**20, logging_level="warning")
    try:
        yield ray
    finally:
        ray.shutdown()
