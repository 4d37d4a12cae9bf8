#!/usr/bin/env python3
"""bench/probes: error against time for SH irradiance (1–3 bands, windowed or not), Monte Carlo irradiance
maps (64 … 4096 samples) and the GGX specular prefilter (16 … 4096 samples, with and without filtered
importance sampling), each against its brute-force reference, on every HDRI in ../shared/scenes/hdri;
and every level of the default specular chain on each map and on a sky with a 1.5° sun of 5000.

    python3 bench/probes/bench_probes.py [--out bench/probes/results]

Needs `make build` (build/bench/probes_bench), numpy and matplotlib. Filament cmgen's defaults (256² base,
1024 samples per texel) are the specular reference setting: the 1024-sample points in the chart.
"""
import argparse
import csv
import glob
import io
import os
import subprocess
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BENCH = os.path.join(ROOT, "build", "bench", "probes_bench")
HDRI = os.path.abspath(os.path.join(ROOT, "..", "shared", "scenes", "hdri"))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "probes", "results"))
    a = ap.parse_args()
    if not os.path.exists(BENCH):
        sys.exit("bench_probes: %s is missing: run `make build` first" % BENCH)
    maps = sorted(glob.glob(os.path.join(HDRI, "*.hdr")))
    if not maps:
        sys.exit("bench_probes: no HDRIs in %s" % HDRI)
    p = subprocess.run([BENCH] + maps, capture_output=True, text=True, check=True)
    rows = list(csv.DictReader(io.StringIO(p.stdout)))
    for r in rows:
        r["seconds"] = float(r["seconds"])
        r["relative_error"] = float(r["relative_error"])
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "results.csv"), "w") as f:
        f.write(p.stdout)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    names = sorted({r["map"] for r in rows if r["method"] == "sh"})  # the HDRIs (not the synthetic sun sky)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(13, 5))
    for i, m in enumerate(names):
        c = plt.cm.tab10(i)
        mc = [r for r in rows if r["map"] == m and r["method"] == "mc"]
        ax1.loglog([r["seconds"] for r in mc], [100 * r["relative_error"] for r in mc], "-", color=c, lw=1,
                   label=m.replace("_1k.hdr", "").replace(".hdr", ""))
        sh = [r for r in rows if r["map"] == m and r["method"] == "sh" and r["setting"] == "bands-3"]
        ax1.loglog([r["seconds"] for r in sh], [100 * r["relative_error"] for r in sh], "s", color=c, ms=7)
        for method, style in (("specular-fis", "o-"), ("specular-plain", "x:")):
            sp = [r for r in rows if r["map"] == m and r["method"] == method]
            ax2.loglog([r["seconds"] for r in sp], [100 * r["relative_error"] for r in sp], style, color=c, lw=1,
                       label=(m.replace("_1k.hdr", "").replace(".hdr", "") if method == "specular-fis" else None))
    ax1.set_title("irradiance: MC 64…4096 samples (lines), SH9 (squares)")
    ax1.set_xlabel("seconds (2 cores)")
    ax1.set_ylabel("mean |E − E_brute force| / mean E (%)")
    ax1.grid(True, which="both", alpha=0.3)
    ax1.legend(fontsize=7)
    ax2.set_title("specular, roughness 0.5: FIS (o, solid) vs plain (x, dotted), 16…4096 samples")
    ax2.set_xlabel("seconds (2 cores)")
    ax2.set_ylabel("mean error / mean brute force (%)")
    ax2.grid(True, which="both", alpha=0.3)
    ax2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "error_vs_time.png"), dpi=100)

    def get(m, method, setting):
        for r in rows:
            if r["map"] == m and r["method"] == method and r["setting"] == setting:
                return r
        return None

    out = ["Measured %s on %d cores with `python3 bench/probes/bench_probes.py`." % (time.strftime("%Y-%m-%d %H:%M"), os.cpu_count()),
           "", "## Irradiance: mean relative error against the brute-force sum over every texel", "",
           "| map | SH 1 band | SH 2 bands | SH 3 bands | SH 3, windowed | ringing (min E / mean E) | MC 64 | MC 256 | MC 1024 | MC 4096 |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for m in names:
        cells = [get(m, "sh", "bands-%d" % b) for b in (1, 2, 3)] + [get(m, "sh-windowed", "bands-3")]
        ring = get(m, "ringing", "unwindowed")
        mcs = [get(m, "mc", "samples-%d" % n) for n in (64, 256, 1024, 4096)]
        out.append("| %s | %s | %s |" % (m, " | ".join("%.2f%%" % (100 * c["relative_error"]) for c in cells),
                                        "%.3f | " % ring["relative_error"] + " | ".join("%.1f%%" % (100 * c["relative_error"]) for c in mcs)))
    out += ["", "## Specular (roughness 0.5): mean relative error against the brute-force GGX convolution", "",
            "| map | FIS 16 | FIS 64 | FIS 256 | FIS 1024 (cmgen) | FIS 4096 | plain 16 | plain 256 | plain 1024 | plain 4096 |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for m in names:
        fis = [get(m, "specular-fis", "samples-%d" % n) for n in (16, 64, 256, 1024, 4096)]
        plain = [get(m, "specular-plain", "samples-%d" % n) for n in (16, 256, 1024, 4096)]
        out.append("| %s | %s | %s |" % (m, " | ".join("%.1f%%" % (100 * c["relative_error"]) for c in fis),
                                        " | ".join("%.1f%%" % (100 * c["relative_error"]) for c in plain)))
    level_maps = ["sun-1.5deg-5000"] + names
    for size in (32, 128):
        out += ["", "## Every level of the default chain (1024 samples, FIS), %d² source: mean relative error" % size, "",
                "| map | roughness 0.25 | 0.5 | 0.75 | 1 | seconds (whole chain) |", "|---|---|---|---|---|---|"]
        for m in level_maps:
            cells = [get(m, "specular-level-%d" % size, "roughness-%.2f" % r) for r in (0.25, 0.5, 0.75, 1.0)]
            if None in cells:
                continue
            out.append("| %s | %s | %.3f |" % (m, " | ".join("%.1f%%" % (100 * c["relative_error"]) for c in cells),
                                              cells[0]["seconds"]))
    with open(os.path.join(a.out, "table.md"), "w") as f:
        f.write("\n".join(out) + "\n")
    print("\n".join(out))


if __name__ == "__main__":
    main()
