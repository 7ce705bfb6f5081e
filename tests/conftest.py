"""Shared test setup."""

import os

# One torch thread: on 2 shared cores, torch's thread pool spin-waits and runs ~20x slower under load.
os.environ.setdefault("OMP_NUM_THREADS", "1")

import torch  # noqa: E402

torch.set_num_threads(1)
