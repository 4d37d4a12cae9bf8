#!/usr/bin/env python3
"""bench/bake: kiln's bake, speed against accuracy.

(a) Speed. For each scene, `kiln bake` with the given settings, then `bake_bench rays` tracing the same
    number of incoherent rays through the same triangles, with the bake's own mix of closest-hit and
    occlusion rays, in the same run: the bake's rays per second as a fraction of what a plain Embree loop
    does on this machine. The plain loop is timed with the bake's scene flags (RTC_SCENE_FLAG_ROBUST, high
    quality BVH) and with Embree's defaults.
(b) Accuracy against time. `bake_bench convergence`: relative RMS error for 16 … 4096 samples per texel on
    the analytic scenes (furnace room, sphere light) and on the Cornell box against a 16384-sample bake;
    a log-log chart of error against seconds. Where the Mitsuba 3 wheel is installed, Mitsuba's irradiance
    at the reference's texel points checks the reference itself (mitsuba_reference.py).
(c) The living room (../shared/scenes/living-room-godot) with a sun through its windows and a sky at 16
    texels per metre and 256 samples: its wall time, which (a) also reports.

    python3 bench/bake/bench_bake.py [--out bench/bake/results] [--quick]

Needs `make build` (build/cli/kiln and build/bench/bake_bench), numpy and matplotlib.
"""
import argparse
import csv
import io
import json
import os
import platform
import subprocess
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SHARED = os.path.abspath(os.path.join(ROOT, "..", "shared", "scenes"))
KILN = os.path.join(ROOT, "build", "cli", "kiln")
BENCH = os.path.join(ROOT, "build", "bench", "bake_bench")

SPEED_CASES = [
    # name, scene, kiln bake arguments
    ("cornell box", os.path.join(ROOT, "examples", "cornell-box", "cornell-box.gltf"),
     ["--texel-density", "64", "--samples", "256", "--bounces", "3"]),
    ("living room, sun + sky", os.path.join(SHARED, "living-room-godot", "living_room.glb"),
     ["--texel-density", "16", "--samples", "256", "--bounces", "2", "--sky", "0.6,0.7,1.0",
      "--sun", "-0.4,-0.6,-0.7,20", "--sun-angle", "0.53"]),
    ("zdm2, sun + sky", os.path.join(SHARED, "zdm2-sauerbraten", "zdm2.glb"),
     ["--texel-density", "4", "--samples", "64", "--bounces", "2", "--sky", "1,1,1", "--sun", "-0.3,-1,-0.2,5"]),
]


def run(cmd, **kw):
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if p.returncode != 0:
        raise RuntimeError("%s failed (%d): %s" % (" ".join(cmd[:3]), p.returncode, p.stderr.strip()[-400:]))
    return p, time.perf_counter() - t0


def speed(quick, repeats=3):
    """Each case `repeats` times, bake and plain loops back to back each time; the median of the ratios
    (this machine is shared: one pair can land in a busy stretch, the median of several does not)."""
    import statistics
    rows = []
    for name, scene, args in SPEED_CASES:
        if not os.path.exists(scene):
            print("skip %s: %s is absent" % (name, scene), file=sys.stderr)
            continue
        if quick:
            args = [a if a not in ("256", "64") else "16" for a in args]
        def plain_loop(n, shadow, robust):
            p, _ = run([BENCH, "rays", scene, "--rays", str(n), "--shadow-fraction", "%.6f" % shadow, "--robust", robust])
            return json.loads(p.stdout)["rays_per_second"]

        runs = []
        mix = None  # (rays, shadow fraction) of the bake, known after its first run
        for _ in range(repeats):
            # The robust loop runs just before and just after the bake (after the first run, which finds the
            # ray count and mix): the mean of the two follows the machine's load through the bake.
            before = plain_loop(mix[0], mix[1], "1") if mix else None
            with tempfile.TemporaryDirectory() as out:
                _, wall = run([KILN, "bake", "-q", scene, "-o", out] + args)
                stats = json.load(open(os.path.join(out, "bake.json")))["stats"]
            rays = stats["rays"]
            mix = (min(rays, 40_000_000), stats["shadow_rays"] / rays if rays else 0.5)
            after = plain_loop(mix[0], mix[1], "1")
            plain = {"1": after if before is None else 0.5 * (before + after), "0": plain_loop(mix[0], mix[1], "0")}
            runs.append({"wall": wall, "stats": stats, "plain": plain,
                         "ratio_robust": stats["rays_per_second"] / plain["1"],
                         "ratio_default": stats["rays_per_second"] / plain["0"]})
        med = sorted(runs, key=lambda r: r["ratio_robust"])[len(runs) // 2]  # the median run
        stats = med["stats"]
        row = {"case": name, "args": " ".join(args), "repeats": repeats,
               "wall_seconds": statistics.median(r["wall"] for r in runs), "bake_seconds": stats["seconds"],
               "rays": stats["rays"], "shadow_fraction": stats["shadow_rays"] / max(stats["rays"], 1),
               "bake_rays_per_second": stats["rays_per_second"],
               "plain_robust_rays_per_second": med["plain"]["1"], "plain_default_rays_per_second": med["plain"]["0"],
               "ratio_robust": med["ratio_robust"], "ratio_default": med["ratio_default"],
               "ratios_robust_all": [r["ratio_robust"] for r in runs],
               "texels": stats["texels"], "invalid_texels": stats["invalid_texels"], "stages": stats["stages"]}
        print("%-24s wall %6.2f s  bake %5.2f Mrays/s  plain %5.2f (robust) %5.2f (default)  ratio %.0f%% / %.0f%%"
              "  (robust, each run: %s)" % (
                  name, row["wall_seconds"], row["bake_rays_per_second"] / 1e6, row["plain_robust_rays_per_second"] / 1e6,
                  row["plain_default_rays_per_second"] / 1e6, 100 * row["ratio_robust"], 100 * row["ratio_default"],
                  " ".join("%.0f%%" % (100 * x) for x in row["ratios_robust_all"])), file=sys.stderr)
        rows.append(row)
    return rows


def convergence(quick, dump):
    cornell = os.path.join(ROOT, "examples", "cornell-box", "cornell-box.gltf")
    cmd = [BENCH, "convergence", "--cornell", cornell, "--max-samples", "256" if quick else "4096",
           "--reference-samples", "2048" if quick else "16384", "--dump", dump]
    p, _ = run(cmd)
    sys.stderr.write(p.stderr)
    return [dict(r, samples=int(r["samples"]), seconds=float(r["seconds"]), rays=int(r["rays"]),
                 relative_rms=float(r["relative_rms"])) for r in csv.DictReader(io.StringIO(p.stdout))]


def mitsuba(dump, quick):
    """Mitsuba 3's irradiance at the reference's texel points, when its wheel is installed."""
    try:
        import mitsuba  # noqa: F401
    except ImportError:
        return {"note": "mitsuba is not installed (pip install mitsuba==3.9.1 drjit==1.5.0): no Mitsuba reference"}
    p, _ = run([sys.executable, os.path.join(ROOT, "bench", "bake", "mitsuba_reference.py"), dump, "--bounces", "3",
                "--points", "50" if quick else "200", "--spp", "4096" if quick else "32768"])
    j = json.loads(p.stdout)
    j.pop("per_point")
    return j


def chart(conv, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7.5, 5))
    for scene in dict.fromkeys(r["scene"] for r in conv):
        rs = [r for r in conv if r["scene"] == scene]
        xs, ys = [r["seconds"] for r in rs], [100 * r["relative_rms"] for r in rs]
        ax.loglog(xs, ys, "o-", label=scene)
        for r, x, y in zip(rs, xs, ys):
            if r["samples"] in (16, 256, 4096):
                ax.annotate("%d spp" % r["samples"], (x, y), textcoords="offset points", xytext=(4, 4), fontsize=8)
    # The Monte Carlo rate: error ∝ time^-1/2.
    r0 = conv[0]
    xs = [r0["seconds"], r0["seconds"] * 256]
    ax.loglog(xs, [100 * r0["relative_rms"], 100 * r0["relative_rms"] / 16], "k:", lw=1, label="slope −½ (Monte Carlo)")
    ax.set_xlabel("bake time (s, 2 cores)")
    ax.set_ylabel("relative RMS error of E (%)")
    ax.set_title("kiln bake: error against time, 16 … 4096 samples per texel")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def table(speed_rows, conv, mi):
    out = ["## (a) Rays per second against a plain Embree loop (same scene, same ray count and mix, same run)", "",
           "Each case ran %d times, the robust plain loop just before and just after each bake (their mean is the"
           " figure: it follows the machine's load through the bake); the row is the run with the median ratio,"
           " and the last column lists every run's." % (speed_rows[0]["repeats"] if speed_rows else 0), "",
           "| case | wall time | bake Mrays/s | plain loop Mrays/s (robust / default flags) | bake ÷ plain (robust / default) | texels (invalid) | each run (robust) |",
           "|---|---|---|---|---|---|---|"]
    for r in speed_rows:
        out.append("| %s | %.2f s | %.2f | %.2f / %.2f | **%.0f%%** / %.0f%% | %d (%d) | %s |" % (
            r["case"], r["wall_seconds"], r["bake_rays_per_second"] / 1e6, r["plain_robust_rays_per_second"] / 1e6,
            r["plain_default_rays_per_second"] / 1e6, 100 * r["ratio_robust"], 100 * r["ratio_default"],
            r["texels"], r["invalid_texels"], " ".join("%.0f%%" % (100 * x) for x in r["ratios_robust_all"])))
    out += ["", "## (b) Relative RMS error of E against time", "",
            "| scene | samples/texel | seconds | rays | relative RMS |", "|---|---|---|---|---|"]
    for r in conv:
        out.append("| %s | %d | %.3f | %d | %.3f%% |" % (r["scene"], r["samples"], r["seconds"], r["rays"],
                                                      100 * r["relative_rms"]))
    out += ["", "## (b') The Cornell box against Mitsuba 3", ""]
    if "note" in mi:
        out.append(mi["note"])
    else:
        out += ["Mitsuba 3 (`scalar_rgb`, path tracer, max_depth 4 = 3 bounces) with an irradiance meter at %d of"
                " the 16384-sample reference's texel points, %d samples each:" % (mi["points"], mi["spp"]), "",
                "| mean E kiln ÷ Mitsuba | standard error | relative RMS kiln − Mitsuba | Mitsuba's own noise | Mitsuba seconds |",
                "|---|---|---|---|---|",
                "| %.4f | %.4f | %.2f%% | %.2f%% | %.1f |" % (mi["mean_kiln_over_mitsuba"], mi["mean_ratio_standard_error"],
                                                         100 * mi["relative_rms_kiln_vs_mitsuba"],
                                                         100 * mi["mitsuba_relative_noise"], mi["seconds"])]
    return "\n".join(out) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "bake", "results"))
    ap.add_argument("--quick", action="store_true", help="fewer samples: a smoke run, not a measurement")
    ap.add_argument("--repeats", type=int, default=3, help="runs of each speed case; the median ratio is reported")
    a = ap.parse_args()
    for exe in (KILN, BENCH):
        if not os.path.exists(exe):
            sys.exit("bench_bake: %s is missing: run `make build` first" % exe)
    os.makedirs(a.out, exist_ok=True)
    speed_rows = speed(a.quick, a.repeats)
    with tempfile.TemporaryDirectory() as dump:
        conv = convergence(a.quick, dump)
        mi = mitsuba(dump, a.quick)
    chart(conv, os.path.join(a.out, "error_vs_time.png"))
    meta = {"date": time.strftime("%Y-%m-%d %H:%M"), "machine": platform.processor() or platform.machine(),
            "cores": os.cpu_count(), "command": "python3 bench/bake/bench_bake.py" + (" --quick" if a.quick else "")}
    json.dump({"meta": meta, "speed": speed_rows, "convergence": conv, "mitsuba": mi},
              open(os.path.join(a.out, "results.json"), "w"), indent=1)
    with open(os.path.join(a.out, "table.md"), "w") as f:
        f.write("Measured %s on %d cores with `%s`.\n\n" % (meta["date"], meta["cores"], meta["command"]))
        f.write(table(speed_rows, conv, mi))
    print(open(os.path.join(a.out, "table.md")).read())


if __name__ == "__main__":
    main()
