#!/usr/bin/env python3
"""bench/runtime: kiln view's tiled lighting pass against shading every light in every pixel.

Bakes the example Cornell box (as `make demo` does), then runs build/bench/runtime_bench for a sweep of
dynamic point-light counts at 960x540 and for three frame sizes at 64 lights. Writes results/results.json,
results/table.md and docs/images/runtime_lights_vs_time.png. Speed: median frame time; accuracy: the
largest difference between the culled and the unculled HDR frame, relative to the brightest pixel.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
KILN = os.path.join(ROOT, "build", "cli", "kiln")
BENCH = os.path.join(ROOT, "build", "bench", "runtime_bench")


def bench(bake, lights, size, frames):
    p = subprocess.run([BENCH, bake, "--lights", str(lights), "--size", size, "--frames", str(frames)],
                       capture_output=True, text=True, check=True)
    return json.loads(p.stdout)


def chart(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5))
    xs = [max(r["lights"], 1) for r in rows]
    ax.loglog(xs, [1e3 * r["culled_seconds"] for r in rows], "o-", label="tiled: lights culled per 16×16 tile")
    ax.loglog(xs, [1e3 * r["all_seconds"] for r in rows], "s--", label="every light in every pixel")
    for r, x in zip(rows, xs):
        ax.annotate("Δ %.0e" % r["max_relative_difference"] if r["max_relative_difference"] > 0 else "Δ 0",
                    (x, 1e3 * r["culled_seconds"]), textcoords="offset points", xytext=(2, -12), fontsize=7)
    ax.set_xlabel("dynamic point lights (0 plotted at 1)")
    ax.set_ylabel("frame time (ms, 960×540, llvmpipe on 2 cores)")
    ax.set_title("kiln view: tiled deferred lighting, frame time against lights\n"
                 "(Δ: largest difference culled − all, relative to the brightest pixel)", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "runtime", "results"))
    ap.add_argument("--frames", type=int, default=5)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        bake = os.path.join(tmp, "baked")
        subprocess.run([KILN, "bake", "-q", os.path.join(ROOT, "examples", "cornell-box", "cornell-box.gltf"), "-o", bake,
                        "--texel-density", "64", "--samples", "64", "--bounces", "2", "--probes", "2,2,2"], check=True)
        sweep = []
        for n in (0, 4, 16, 64, 256, 1024):
            r = bench(bake, n, "960x540", args.frames)
            print("%5d lights: tiled %7.1f ms, all %8.1f ms, max relative difference %.2g" % (
                n, 1e3 * r["culled_seconds"], 1e3 * r["all_seconds"], r["max_relative_difference"]), file=sys.stderr)
            sweep.append(r)
        sizes = []
        for size in ("480x270", "960x540", "1920x1080"):
            r = bench(bake, 64, size, args.frames)
            print("%9s, 64 lights: tiled %7.1f ms, all %8.1f ms" % (size, 1e3 * r["culled_seconds"], 1e3 * r["all_seconds"]),
                  file=sys.stderr)
            sizes.append(r)
    json.dump({"lights": sweep, "sizes": sizes}, open(os.path.join(args.out, "results.json"), "w"), indent=1)
    out = ["## Frame time against dynamic lights (960×540, the example Cornell box)", "",
           "| lights | tiled (ms) | every light everywhere (ms) | speed-up | max relative difference |", "|---|---|---|---|---|"]
    for r in sweep:
        out.append("| %d | %.1f | %.1f | %.1f× | %.1e |" % (r["lights"], 1e3 * r["culled_seconds"], 1e3 * r["all_seconds"],
                                                         r["all_seconds"] / r["culled_seconds"], r["max_relative_difference"]))
    out += ["", "## Frame time against size (64 lights)", "", "| size | tiled (ms) | every light (ms) | Mpixel/s (tiled) |",
            "|---|---|---|---|"]
    for r in sizes:
        out.append("| %dx%d | %.1f | %.1f | %.1f |" % (r["width"], r["height"], 1e3 * r["culled_seconds"], 1e3 * r["all_seconds"],
                                                    r["width"] * r["height"] / r["culled_seconds"] / 1e6))
    out += ["", "Renderer: %s. Command: `python3 bench/runtime/bench_runtime.py`." % sweep[0]["renderer"]]
    open(os.path.join(args.out, "table.md"), "w").write("\n".join(out) + "\n")
    chart(sweep, os.path.join(ROOT, "docs", "images", "runtime_lights_vs_time.png"))


if __name__ == "__main__":
    main()
