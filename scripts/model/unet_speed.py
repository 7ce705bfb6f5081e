"""Benchmark the diffusion U-Net on this machine: training steps/s and forward-pass latency.

    python scripts/model/unet_speed.py [--dims 16 32 64] [--threads 1 2] [--steps 5] [--batch 128 ...] [--compile]

Training step = the real loop body (ε-loss, backward, clip, Adam). Reported numbers are medians
over --steps timed repetitions after one warm-up; steps/s is wall time, cpu ms/step is this process's CPU
time (time.process_time, all its threads), the fair measure on a shared machine. --compile adds a row per
config with the network wrapped in torch.compile (inductor; its first call compiles, outside the timing). Forward latency is measured at N = 1, 10, 32
trajectories (one robot team per batch), as the sampler calls the network once per DDIM step.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import torch

from planners.diffusion.process import DiffusionSchedule
from planners.diffusion.unet import UNet, UNetConfig, count_parameters
from simplan.startup import apply_thread_policy


def _median_time(fn, reps: int, cpu: bool = False) -> float:
    fn()  # warm-up (allocator, oneDNN kernel selection, torch.compile's compilation)
    clock = time.process_time if cpu else time.perf_counter
    times = []
    for _ in range(reps):
        t0 = clock()
        fn()
        times.append(clock() - t0)
    return statistics.median(times)


def bench(
    dim: int, threads: int, steps: int, batch: int, forward_ns: list[int], compiled: bool = False
) -> dict:
    apply_thread_policy(threads)
    torch.manual_seed(0)
    net = UNet(UNetConfig(dim=dim))
    model = torch.compile(net) if compiled else net
    sched = DiffusionSchedule()
    opt = torch.optim.Adam(net.parameters(), lr=1e-4)
    g = torch.Generator().manual_seed(0)
    x0 = torch.randn(batch, 60, 2) * 0.2

    def train_step():
        loss = sched.loss(model, x0, g)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(net.parameters(), 1.0)
        opt.step()

    row = {
        "dim": dim,
        "params": count_parameters(net),
        "threads": threads,
        "batch": batch,
        "compiled": compiled,
    }
    row["train_steps_per_s"] = 1.0 / _median_time(train_step, steps)
    row["train_cpu_ms"] = 1e3 * _median_time(train_step, steps, cpu=True)
    model.eval()
    for n in forward_ns:
        x = torch.randn(n, 60, 2)
        k = torch.full((n,), 500, dtype=torch.long)
        with torch.no_grad():
            row[f"fwd_ms_N{n}"] = 1e3 * _median_time(lambda x=x, k=k: model(x, k), max(steps, 5))
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dims", type=int, nargs="+", default=[16, 32, 64])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--steps", type=int, default=5, help="timed training steps per config (median)")
    ap.add_argument("--batch", type=int, nargs="+", default=[128])
    ap.add_argument("--compile", action="store_true", help="also time each config under torch.compile")
    ap.add_argument("--forward-n", type=int, nargs="+", default=[1, 10, 32])
    a = ap.parse_args()
    print(f"platform: {platform.platform()}  python {platform.python_version()}  torch {torch.__version__}")
    print(
        f"cpu: {platform.processor() or platform.machine()}  os.cpu_count={os.cpu_count()}  "
        f"affinity={len(os.sched_getaffinity(0)) if hasattr(os, 'sched_getaffinity') else '?'}  "
        f"torch default threads={torch.get_num_threads()}"
    )
    fwd = " ".join(f"fwd N={n:<3d}" for n in a.forward_n)
    print(
        f"{'dim':>4} {'params':>9} {'thr':>3} {'batch':>5} {'compiled':>8} {'steps/s':>8} {'cpu ms/step':>11}  {fwd}   (forward in ms)"
    )
    for dim in a.dims:
        for thr in a.threads:
            for batch in a.batch:
                for compiled in (False, True) if a.compile else (False,):
                    r = bench(dim, thr, a.steps, batch, a.forward_n, compiled)
                    f = " ".join(f"{r[f'fwd_ms_N{n}']:9.2f}" for n in a.forward_n)
                    print(
                        f"{dim:>4} {r['params']:>9,} {thr:>3} {batch:>5} {str(compiled):>8} "
                        f"{r['train_steps_per_s']:>8.2f} {r['train_cpu_ms']:>11.1f}  {f}",
                        flush=True,
                    )


if __name__ == "__main__":
    main()
