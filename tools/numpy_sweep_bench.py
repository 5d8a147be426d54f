#!/usr/bin/env python3
"""The NumPy side of the sweep benchmark (benches/sweep.rs, BENCHMARKS.md).

Reads the samples that `cargo bench --bench sweep` writes
(target/sweep-bench/planter_1000.json: per sample M, C, K, E0, E1 from symdyn, and
symdyn's eigenvalues and FRF peaks) and does the same work per sample in NumPy:

    A = [0, I; -M^-1 K, -M^-1 C],  B = [M^-1 E1; M^-1 (E0 - C M^-1 E1)]
    eigenvalues: numpy.linalg.eigvals(A)
    FRF: x = numpy.linalg.solve(j w I - A, B w) per frequency, H = x[output]; its peak:
    the grid's largest |H|, refined between its grid neighbours by golden-section search in
    log-frequency (60 steps, as symdyn's peak finder; an end of the grid stays)

It first checks its numbers against symdyn's (eigenvalues 1e-8 relative to |lambda|max,
peak frequency 1e-6 relative (the top of a resonance is flat: |H| there moves by 1e-16
over 1e-8 of the frequency), peak magnitude 1e-9 relative), then times the whole loop over the
samples `--repeat` times and prints the best and the median in ms. `--batched` also
times a variant that stacks the frequencies into one numpy.linalg.solve call.

    .venv-ci/bin/python tools/numpy_sweep_bench.py target/sweep-bench/planter_1000.json
"""

import argparse
import json
import statistics
import sys
import time

import numpy as np


def state_space(s):
    if "E2" in s:
        # Base motion (issue 23): B and the outputs' feedthrough D, D1 differ; not built here.
        sys.exit("numpy_sweep_bench: the samples have E2 (base motion), which this benchmark does not handle")
    m, c, k, e0, e1 = (np.array(s[key]) for key in ("M", "C", "K", "E0", "E1"))
    n = m.shape[0]
    minv_e1 = np.linalg.solve(m, e1)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -np.linalg.solve(m, k)
    a[n:, n:] = -np.linalg.solve(m, c)
    b = np.vstack([minv_e1, np.linalg.solve(m, e0 - c @ minv_e1)])
    return a, b


def golden_max(lo, hi, f):
    """The maximum of a unimodal f on [lo, hi] by 60 golden-section steps: (argmax, max)."""
    r = (5 ** 0.5 - 1) / 2
    x1, x2 = hi - r * (hi - lo), lo + r * (hi - lo)
    m1, m2 = f(x1), f(x2)
    for _ in range(60):
        if m1 < m2:
            lo, x1, m1 = x1, x2, m2
            x2 = lo + r * (hi - lo)
            m2 = f(x2)
        else:
            hi, x2, m2 = x2, x1, m1
            x1 = hi - r * (hi - lo)
            m1 = f(x1)
    return (x1, m1) if m1 > m2 else (x2, m2)


def refined(a, bw, outputs, freqs, mag, best):
    """Each output's grid peak refined between its grid neighbours (module docs)."""
    eye = np.eye(a.shape[0])
    peaks = []
    for j, i in enumerate(best):
        f, m = freqs[i], mag[i, j]
        if 0 < i < len(freqs) - 1:
            def at(log_f):
                w = 2 * np.pi * np.exp(log_f)
                return abs(np.linalg.solve(1j * w * eye - a, bw)[outputs[j]])
            x, top = golden_max(np.log(freqs[i - 1]), np.log(freqs[i + 1]), at)
            if top >= m:
                f, m = np.exp(x), top
        peaks.append((f, m))
    return peaks


def frf_peaks(a, bw, omegas, outputs, freqs):
    eye = np.eye(a.shape[0])
    h = np.empty((len(omegas), len(outputs)), dtype=complex)
    for i, w in enumerate(omegas):
        h[i] = np.linalg.solve(1j * w * eye - a, bw)[outputs]
    mag = np.abs(h)
    return refined(a, bw, outputs, freqs, mag, mag.argmax(axis=0))


def frf_peaks_batched(a, bw, omegas, outputs, freqs):
    eye = np.eye(a.shape[0])
    lhs = 1j * omegas[:, None, None] * eye - a
    x = np.linalg.solve(lhs, np.broadcast_to(bw, (len(omegas), len(bw)))[..., None])[..., 0]
    mag = np.abs(x[:, outputs])
    return refined(a, bw, outputs, freqs, mag, mag.argmax(axis=0))


def one_sample(s, plan, frf):
    a, b = state_space(s)
    eig = np.linalg.eigvals(a)
    peaks = frf(a, b @ plan["weights"], plan["omegas"], plan["outputs"], plan["freqs"])
    return eig, peaks


def check(data, plan, frf):
    """symdyn's eigenvalues and peaks against NumPy's; returns the worst relative errors."""
    worst_eig, worst_peak = 0.0, 0.0
    for index, s in enumerate(data["samples"]):
        eig, peaks = one_sample(s, plan, frf)
        theirs = np.array([complex(re, im) for re, im in s["eigenvalues"]])
        scale = np.abs(theirs).max()
        # Each symdyn eigenvalue against its nearest NumPy one (the orders differ).
        err = max(np.abs(eig - l).min() for l in theirs) / scale
        worst_eig = max(worst_eig, err)
        for (f, mag), (tf, tmag) in zip(peaks, s["peaks"]):
            if abs(f - tf) > 1e-6 * tf:
                sys.exit(f"sample {index}: NumPy's peak at {f} Hz, symdyn's at {tf} Hz")
            worst_peak = max(worst_peak, abs(mag - tmag) / abs(tmag))
        if worst_eig > 1e-8 or worst_peak > 1e-9:
            sys.exit(f"sample {index}: eigenvalues {worst_eig:.3g}, peak {worst_peak:.3g} apart")
    return worst_eig, worst_peak


def timed(data, plan, frf, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for s in data["samples"]:
            one_sample(s, plan, frf)
        times.append((time.perf_counter() - t0) * 1e3)
    return min(times), statistics.median(times)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("samples", help="the JSON that benches/sweep.rs writes")
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--check-only", action="store_true", help="compare, do not time")
    p.add_argument("--batched", action="store_true", help="also time one solve call per sample")
    args = p.parse_args()
    with open(args.samples) as f:
        data = json.load(f)
    freqs = np.array(data["freqs_hz"])
    plan = {
        "weights": np.array(data["weights"]),
        "outputs": np.array(data["outputs"], dtype=int),
        "freqs": freqs,
        "omegas": 2 * np.pi * freqs,
    }
    n = len(data["samples"])
    eig_err, peak_err = check(data, plan, frf_peaks)
    print(f"checked {n} samples against symdyn: eigenvalues {eig_err:.2e}, "
          f"FRF peaks {peak_err:.2e} relative")
    if args.check_only:
        return
    variants = [("per-frequency solve", frf_peaks)]
    if args.batched:
        check(data, plan, frf_peaks_batched)
        variants.append(("batched solve", frf_peaks_batched))
    print(f"numpy {np.__version__}, {n} samples, {len(freqs)} FRF points")
    for name, frf in variants:
        best, median = timed(data, plan, frf, args.repeat)
        print(f"numpy_sweep ({name}): best {best:.1f} ms, median {median:.1f} ms "
              f"of {args.repeat} runs")


if __name__ == "__main__":
    main()
