#!/usr/bin/python3
"""PyTorch side by side with bench_learning (issue 5, benchmarks): the same 21 x 128 MLP (4 -> 1, ReLU,
linear output, L1 loss, Adam with epsilon 1e-7, batch 32, 800 tuples, the same smooth target as
bench_learning) trained for some epochs, and single-sample inference, in PyTorch (Debian's
python3-torch 1.13 with OpenBLAS: bench/learning/install_torch_bench.sh) and in our library
(build/bin/bench_learning, run by this script in the same session). Prints the figures and the
ratios (PyTorch / ours). Run with /usr/bin/python3: the python3 on PATH cannot see Debian's packages.

    bench/learning/install_torch_bench.sh
    /usr/bin/python3 bench/learning/torch_side_by_side.py [--build build] [--epochs 20] [--samples 3000]
"""
import argparse
import json
import math
import os
import random
import resource
import subprocess
import sys
import time


def cpu_seconds():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def torch_figures(epochs, samples, seed):
    import torch

    torch.manual_seed(seed)
    rng = random.Random(seed)
    x = torch.tensor([[rng.random() for _ in range(4)] for _ in range(800)], dtype=torch.float32)
    y = (0.5 + 0.3 * torch.sin(3.0 * x[:, 0]) * x[:, 1] + 0.2 * x[:, 2] * x[:, 3]).unsqueeze(1)
    layers, width = 21, 128
    modules, n_in = [], 4
    for _ in range(layers):
        lin = torch.nn.Linear(n_in, width)
        torch.nn.init.xavier_uniform_(lin.weight)
        torch.nn.init.zeros_(lin.bias)
        modules += [lin, torch.nn.ReLU()]
        n_in = width
    out = torch.nn.Linear(n_in, 1)
    torch.nn.init.xavier_uniform_(out.weight)
    torch.nn.init.zeros_(out.bias)
    net = torch.nn.Sequential(*modules, out)
    opt = torch.optim.Adam(net.parameters(), lr=1e-3, eps=1e-7)
    loss_fn = torch.nn.L1Loss()

    def epoch():
        perm = torch.randperm(800)
        for i in range(0, 800, 32):
            idx = perm[i:i + 32]
            opt.zero_grad(set_to_none=True)
            loss = loss_fn(net(x[idx]), y[idx])
            loss.backward()
            opt.step()

    epoch()  # warm-up (allocations, thread pool)
    w0, c0 = time.perf_counter(), cpu_seconds()
    for _ in range(epochs):
        epoch()
    wall_epoch = (time.perf_counter() - w0) / epochs
    cpu_epoch = (cpu_seconds() - c0) / epochs

    net.eval()
    sample = torch.full((1, 4), 0.3)
    with torch.no_grad():
        for _ in range(100):
            net(sample)
        w0, c0 = time.perf_counter(), cpu_seconds()
        for _ in range(samples):
            net(sample)
        wall_infer = (time.perf_counter() - w0) / samples
        cpu_infer = (cpu_seconds() - c0) / samples
    return {
        "torch_version": torch.__version__,
        "threads": torch.get_num_threads(),
        "blas": loaded_blas(),
        "epoch_wall_s": wall_epoch,
        "epoch_cpu_s": cpu_epoch,
        "infer_wall_s": wall_infer,
        "infer_cpu_s": cpu_infer,
    }


def ours(build):
    exe = os.path.join(build, "bin", "bench_learning")
    if not os.access(exe, os.X_OK):
        sys.exit(f"torch_side_by_side: {exe} missing; build it: cmake --build {build} --target bench_learning")
    run = subprocess.run(
        [exe, "--benchmark_filter=BM_MlpEpoch/21/128|BM_MlpSingleSample/21/128|BM_MlpSingleSampleHalf/21/128",
         "--benchmark_format=json"], check=True, capture_output=True, text=True)
    found = {}
    for b in json.loads(run.stdout)["benchmarks"]:
        scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[b["time_unit"]]
        found[b["name"]] = b
        b["cpu_s"] = b["cpu_time"] * scale
        b["wall_s"] = b["real_time"] * scale
    epoch = found["BM_MlpEpoch/21/128"]
    # The epoch benchmark runs 10 epochs per iteration; epoch_s is CPU seconds per epoch.
    return {
        "epoch_cpu_s": epoch["epoch_s"],
        "epoch_wall_s": epoch["wall_s"] / 10,
        "infer_cpu_s": found["BM_MlpSingleSample/21/128"]["cpu_s"],
        "infer_wall_s": found["BM_MlpSingleSample/21/128"]["wall_s"],
        "infer_half_cpu_s": found["BM_MlpSingleSampleHalf/21/128"]["cpu_s"],
        "infer_half_wall_s": found["BM_MlpSingleSampleHalf/21/128"]["wall_s"],
    }


OPENBLAS_DIR = "/usr/lib/x86_64-linux-gnu/openblas-pthread"


def use_openblas():
    """Re-runs this script with OpenBLAS first on the library path: install_torch_bench.sh leaves the
    reference BLAS as the system's (OpenBLAS as the system BLAS broke our OpenCV-linked services'
    clean stop), so only PyTorch's process gets OpenBLAS."""
    if not os.path.isdir(OPENBLAS_DIR) or OPENBLAS_DIR in os.environ.get("LD_LIBRARY_PATH", "").split(":"):
        return
    env = dict(os.environ)
    env["LD_LIBRARY_PATH"] = ":".join(p for p in (OPENBLAS_DIR, env.get("LD_LIBRARY_PATH", "")) if p)
    os.execve(sys.executable, [sys.executable] + sys.argv, env)


def loaded_blas():
    """The BLAS library mapped into this process (after torch ran a product)."""
    with open("/proc/self/maps") as maps:
        names = {line.split()[-1] for line in maps if "blas" in line.lower()}
    return ", ".join(sorted(os.path.basename(n) if "openblas" not in n else n for n in names)) or "none"


def main():
    use_openblas()
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build", help="build folder with bin/bench_learning (default: build)")
    ap.add_argument("--epochs", type=int, default=20, help="timed PyTorch epochs (default 20)")
    ap.add_argument("--samples", type=int, default=3000, help="timed PyTorch single-sample passes (default 3000)")
    ap.add_argument("--seed", type=int, default=1, help="seed of PyTorch's data and initialisation")
    a = ap.parse_args()
    try:
        t = torch_figures(a.epochs, a.samples, a.seed)
    except ImportError:
        sys.exit("torch_side_by_side: no torch for /usr/bin/python3; run bench/learning/install_torch_bench.sh")
    o = ours(a.build)
    load = os.getloadavg()[0]
    print(f"PyTorch {t['torch_version']} ({t['threads']} threads, BLAS: {t['blas']}) vs datethin::learning, "
          f"21 x 128, 800 tuples, batch 32; load average {load:.1f} on {os.cpu_count()} CPUs")
    print(f"{'':34}{'PyTorch':>14}{'ours':>14}{'ratio':>9}")
    rows = [
        ("epoch, wall [ms]", t["epoch_wall_s"] * 1e3, o["epoch_wall_s"] * 1e3),
        ("epoch, CPU [ms]", t["epoch_cpu_s"] * 1e3, o["epoch_cpu_s"] * 1e3),
        ("single sample, wall [us]", t["infer_wall_s"] * 1e6, o["infer_wall_s"] * 1e6),
        ("single sample, CPU [us]", t["infer_cpu_s"] * 1e6, o["infer_cpu_s"] * 1e6),
        ("single sample float16, wall [us]", t["infer_wall_s"] * 1e6, o["infer_half_wall_s"] * 1e6),
        ("single sample float16, CPU [us]", t["infer_cpu_s"] * 1e6, o["infer_half_cpu_s"] * 1e6),
    ]
    for name, theirs, mine in rows:
        print(f"{name:34}{theirs:14.2f}{mine:14.2f}{theirs / mine:8.1f}x")
    print("ratio = PyTorch / ours (above 1: ours is faster). PyTorch's CPU time adds up all its threads.")


if __name__ == "__main__":
    main()
