#!/usr/bin/env python3
"""bench/bake: a bake's error against Mitsuba 3 as a function of wall time, on level-sized scenes.

For each scene and texel density, N area-weighted random points on the lightmapped front faces get a
Mitsuba 3 reference irradiance E (unbounded path depth, next-event estimation of every emitter; computed
once and cached in OUT/reference-<scene>-<density>.json). Then each kiln configuration of CONFIGS below
bakes the scene, the process's wall time is measured, and its lightmaps are read as an engine reads them
(bilinear at TEXCOORD_1, row 0 at v = 0) at every point, invalid texels included: the median and p90
relative error, the bias (Σ kiln ÷ Σ Mitsuba − 1) over the lit points, the same three over the points whose
texel is valid, and the share of points on invalid texels. Writes OUT/error_vs_time.json (every figure and
command line), OUT/error_vs_time.md (a table per scene) and OUT/error_vs_time_chart.png (median error
against wall time, one panel per scene and density).

    /work/venv-mi/bin/python bench/bake/error_vs_time.py [--only living-room,zdm2] [--densities 10]
        [--configs path-16,path-64,path-256] [--points 300] [--spp 4096] [--out bench/bake/results]
    /work/venv-mi/bin/python bench/bake/error_vs_time.py --quick --only cornell-box   # a smoke run

Needs build/cli/kiln (copied to a temporary folder at the start, so a rebuild does not disturb the run), a
Python with numpy, matplotlib, OpenImageIO, mitsuba==3.9.1 and drjit==1.5.0, and
../shared/tools/lightmap_vs_mitsuba.py (its glTF reader, EXR reader, bilinear lookup and Mitsuba
irradiance). The living room and zdm2 come from ../shared/scenes and are skipped when it is absent.
Mitsuba runs under `nice -n 10`; configurations whose flags `kiln bake --help` does not list are skipped.
"""
import argparse
import glob
import hashlib
import json
import math
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SHARED_TOOLS = os.path.abspath(os.path.join(ROOT, "..", "shared", "tools"))
SHARED_SCENES = os.path.abspath(os.path.join(ROOT, "..", "shared", "scenes"))

# The same lights for every scene. A 0° sun is a delta directional light, exactly Mitsuba's `directional`.
SKY = [0.6, 0.7, 1.0]
SUN = [-0.3, -0.9, -0.3, 10.0]  # the direction the light travels, and its illuminance
LIGHTS = ["--sky", "0.6,0.7,1.0", "--sun", "-0.3,-0.9,-0.3,10", "--sun-angle", "0"]

# name, file (relative to the repository, or to the shared scenes folder), shared?, texel densities
SCENES = [
    ("cornell-box", "examples/cornell-box/cornell-box.gltf", False, [64]),  # bench_bake.py's density
    ("living-room", "living-room-godot/living_room.glb", True, [10, 20]),
    ("zdm2", "zdm2-sauerbraten/zdm2.glb", True, [10, 20]),
]
QUICK_DENSITY = {"cornell-box": 16, "living-room": 2, "zdm2": 2}

# How the reference is computed: a cached reference made otherwise is recomputed.
REFERENCE_METHOD = "lightmap_vs_mitsuba.mitsuba_irradiance; material-less primitives: albedo 0.8 as kiln"

# The bake that fixes the atlas of a (scene, density): any light settings give the same scene.glb.
ATLAS_BAKE = ["--samples", "16", "--bounces", "0"]


def _config(name, pipeline, args, needs=(), path_indirect=False):
    """A kiln configuration: `needs` are (flag, value) pairs `kiln bake --help` must list for it to run;
    `path_indirect` adds `--indirect path` when the kiln at hand has that option."""
    return {"name": name, "pipeline": pipeline, "args": args, "needs": list(needs), "path_indirect": path_indirect}


CONFIGS = (
    # today's path tracer: the "path" curve
    # (with the validity rays and no denoiser, as it was before the cache)
    [_config("path-%d" % n, "path", ["--samples", str(n), "--bounces", "16"]
             + ["--no-denoise", "--validity-rays", "32"], needs=[("--no-denoise", None)], path_indirect=True)
     for n in (16, 32, 64, 128, 256)]
    # the new pipeline's presets, run once `--quality` exists
    + [_config("preset-" + q, "preset", ["--quality", q], needs=[("--quality", q)])
       for q in ("preview", "default", "production")]
    # the default preset without the denoiser (which also filters the cache between passes), and with
    # more samples for about the denoised bake's time
    + [_config("default-no-denoise", "preset", ["--quality", "default", "--no-denoise"], needs=[("--quality", "default")]),
       _config("default-no-denoise-48", "preset", ["--quality", "default", "--no-denoise", "--samples", "48"],
               needs=[("--quality", "default")])]
    # the new pipeline's irradiance cache, run once `--indirect cache` exists
    + [_config("cache-%d" % n, "cache", ["--indirect", "cache", "--samples", str(n)], needs=[("--indirect", "cache")])
       for n in (16, 64, 256, 1024)]
)


def shown_path(path):
    """A path as recorded: relative to the repository when it lies inside it."""
    rel = os.path.relpath(path, ROOT)
    return path if rel.startswith("..") else rel


def log(msg):
    print("error_vs_time: " + msg, file=sys.stderr, flush=True)


def shared_tool():
    """../shared/tools/lightmap_vs_mitsuba.py as a module (glTF and EXR readers, Mitsuba irradiance)."""
    if not os.path.exists(os.path.join(SHARED_TOOLS, "lightmap_vs_mitsuba.py")):
        sys.exit("error_vs_time: %s/lightmap_vs_mitsuba.py is absent: it computes the Mitsuba reference" % SHARED_TOOLS)
    sys.path.insert(0, SHARED_TOOLS)
    import lightmap_vs_mitsuba
    return lightmap_vs_mitsuba


# ---------------------------------------------------------------------------------------------- kiln


def help_lists(help_text, flag, value=None):
    """Whether `kiln bake --help` lists `flag` (and `value` among its choices, when it shows choices)."""
    for line in help_text.splitlines():
        m = re.match(r"\s*(?:-\w,)?%s\b(.*)" % re.escape(flag), line)
        if m:
            choices = re.search(r"\{([^}]*)\}", m.group(1))
            return value is None or choices is None or value in choices.group(1).split(",")
    return False


def config_args(cfg, help_text):
    """The command-line arguments of a configuration, or None when this kiln lacks one of its flags."""
    if not all(help_lists(help_text, f, v) for f, v in cfg["needs"]):
        return None
    extra = ["--indirect", "path"] if cfg["path_indirect"] and help_lists(help_text, "--indirect", "path") else []
    return cfg["args"] + extra


def quick_args(args):
    """--quick: every sample count divided by 4, down to 16 (the cache's default --min-samples)."""
    return [str(max(16, int(a) // 4)) if i > 0 and args[i - 1] == "--samples" else a for i, a in enumerate(args)]


def bake(kiln, scene, density, args, out):
    """One `kiln bake`: (command, wall seconds, None) or (command, wall seconds, its error line)."""
    cmd = [kiln, "bake", "-q", scene, "-o", out] + LIGHTS + ["--texel-density", "%g" % density] + args
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        lines = [ln for ln in (p.stderr + p.stdout).splitlines() if ln.strip()]
        return cmd, wall, "exit %d: %s" % (p.returncode, lines[-1] if lines else "(no output)")
    return cmd, wall, None


def shown_command(cmd, scene_file):
    """The command line as recorded: `kiln` for the temporary copy, the scene relative to the repository."""
    shown = ["kiln"] + cmd[1:]
    shown[3], shown[5] = shown_path(scene_file), "OUT"  # kiln bake -q SCENE -o OUT ...
    return " ".join(shown)


def geometry_hash(tool, glb):
    """SHA-256 of what the points depend on: every lightmapped primitive's page, world positions,
    triangles and TEXCOORD_1, in the order of scene.glb."""
    doc, binchunk = tool.read_glb(glb)
    inst, _ = tool.instances(doc, binchunk)
    h = hashlib.sha256()
    for i in inst:
        if i["uv1"] is None or i["page"] is None:
            continue
        h.update(str(i["page"]).encode())
        for a in (i["pos"], i["tris"], i["uv1"]):
            h.update(np.ascontiguousarray(a).tobytes())
    return "sha256:" + h.hexdigest()


# ------------------------------------------------------------------------------------------ reference


def pick_points(tool, glb, n, seed):
    """n area-weighted random points on lightmapped triangles, on the side of the geometric normal, with
    the shading normal where it agrees with it (as lightmap_vs_mitsuba.sample_points picks them, but
    keeping the points on invalid texels: an engine shows those too)."""
    doc, binchunk = tool.read_glb(glb)
    inst, _ = tool.instances(doc, binchunk)
    lm = [k for k, i in enumerate(inst) if i["uv1"] is not None and i["page"] is not None]
    tris = [(k, t) for k in lm for t in range(len(inst[k]["tris"]))]
    area = np.concatenate([0.5 * np.linalg.norm(np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]), axis=1)
                           for P in (inst[k]["pos"][inst[k]["tris"]] for k in lm)])
    rng = np.random.default_rng(seed)
    pts = []
    for t in rng.choice(len(tris), size=n, p=area / area.sum()):
        k, ti = tris[t]
        i = inst[k]
        tri = i["tris"][ti]
        a, b, c = i["pos"][tri]
        g = np.cross(b - a, c - a)
        g /= np.linalg.norm(g)
        s, r2 = math.sqrt(rng.random()), rng.random()
        bary = np.array([1 - s, s * (1 - r2), s * r2])
        nrm = g
        if i["normals"] is not None:
            ns = bary @ i["normals"][tri]
            if np.linalg.norm(ns) > 1e-6 and np.dot(ns, g) > 0:
                nrm = ns / np.linalg.norm(ns)
        pts.append({"p": (bary @ i["pos"][tri]).tolist(), "n": nrm.tolist(), "page": i["page"],
                    "uv": (bary @ i["uv1"][tri]).tolist(), "primitive": k, "triangle": int(ti), "bary": bary.tolist()})
    return pts


def give_default_material(doc, inst):
    """Primitives without a material get kiln's (scene/src/scene.cpp: default_material(), a light grey
    dielectric, albedo 0.8), not the white of lightmap_vs_mitsuba.material(doc, None)."""
    bare = [i for i in inst if i["material"] is None]
    if bare:
        doc.setdefault("materials", []).append(
            {"name": "kiln_default",
             "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1], "metallicFactor": 0}})
        for i in bare:
            i["material"] = len(doc["materials"]) - 1


def mitsuba_job(job_file):
    """The niced child process: Mitsuba's E at the job's points (lightmap_vs_mitsuba.mitsuba_irradiance)."""
    tool = shared_tool()
    job = json.load(open(job_file))
    doc, binchunk = tool.read_glb(job["glb"])
    inst, lights = tool.instances(doc, binchunk)
    give_default_material(doc, inst)
    t0 = time.perf_counter()
    e, se, variant = tool.mitsuba_irradiance(doc, inst, lights, job["sky"], job["sun"], job["points"], job["spp"],
                                             job["workdir"])
    json.dump({"e": np.asarray(e).tolist(), "se": np.asarray(se).tolist(), "variant": variant,
               "seconds": time.perf_counter() - t0}, open(job["result"], "w"))


def llvm_env():
    """The environment for Mitsuba's llvm variant: DRJIT_LIBLLVM_PATH at the newest system libLLVM unless set
    (Dr.Jit 1.5 needs LLVM 16 or later, and may pick an older one of several)."""
    env = dict(os.environ)
    if "DRJIT_LIBLLVM_PATH" not in env:
        libs = glob.glob("/usr/lib/*/libLLVM.so.*") + glob.glob("/usr/lib/*/libLLVM-[0-9]*.so")
        major = lambda f: int(re.search(r"libLLVM(?:\.so\.|-)(\d+)", f).group(1))  # noqa: E731
        if libs:
            env["DRJIT_LIBLLVM_PATH"] = max(libs, key=major)
    return env


def mitsuba_reference(glb, pts, spp, work):
    """Runs mitsuba_job under `nice -n 10` in a child process; returns its result."""
    d = np.array(SUN[:3]) / np.linalg.norm(SUN[:3])
    job = {"glb": glb, "sky": SKY, "sun": d.tolist() + [SUN[3]], "points": pts, "spp": spp,
           "workdir": os.path.join(work, "mitsuba"), "result": os.path.join(work, "mitsuba-result.json")}
    os.makedirs(job["workdir"], exist_ok=True)
    with open(os.path.join(work, "mitsuba-job.json"), "w") as f:
        json.dump(job, f)
    subprocess.run(["nice", "-n", "10", sys.executable, os.path.abspath(__file__), "--mitsuba-job", f.name], check=True,
                   env=llvm_env())
    return json.load(open(job["result"]))


def reference(tool, kiln, name, scene_file, density, a, work):
    """The cached reference of (scene, density), recomputed when its atlas, lights or sampling differ.
    Bakes the scene once for its atlas; the reference's points hold their TEXCOORD_1 in that atlas."""
    path = os.path.join(a.out, "reference-%s-%g.json" % (name, density))
    bake_dir = os.path.join(work, "atlas-%s-%g" % (name, density))
    cmd, _, err = bake(kiln, scene_file, density, ATLAS_BAKE, bake_dir)
    if err:
        raise RuntimeError("atlas bake failed: " + err)
    glb = os.path.join(bake_dir, "scene.glb")
    key = {"scene": shown_path(scene_file), "texel_density": density, "lights": LIGHTS,
           "geometry_hash": geometry_hash(tool, glb), "points": a.points, "spp": a.spp, "seed": a.seed,
           "method": REFERENCE_METHOD}
    if os.path.exists(path):
        cached = json.load(open(path))
        stale = [k for k in key if cached.get(k) != key[k]]
        if not stale:
            log("%s at %g texels/m: cached reference %s" % (name, density, path))
            return dict(cached, cached=True)
        log("%s at %g texels/m: recomputing the reference (%s changed)" % (name, density, ", ".join(stale)))
    pts = pick_points(tool, glb, a.points, a.seed)
    log("%s at %g texels/m: Mitsuba at %d points, %d samples each (nice -n 10) ..." % (name, density, len(pts), a.spp))
    t0 = time.perf_counter()
    mi = mitsuba_reference(glb, pts, a.spp, work)
    seconds = time.perf_counter() - t0
    e, se = np.array(mi["e"]), np.array(mi["se"])
    want = e.mean(1)
    lit = want > 1e-3 * want.max()
    ref = dict(key, atlas_bake=shown_command(cmd, scene_file), mitsuba_variant=mi["variant"],
               mitsuba_seconds=seconds, date=time.strftime("%Y-%m-%d %H:%M"),
               mitsuba_rel_noise=float(np.median(se.mean(1)[lit] / want[lit])),
               point_list=[dict(q, mitsuba=r, mitsuba_se=s) for q, r, s in zip(pts, e.tolist(), se.tolist())])
    with open(path, "w") as f:
        json.dump(ref, f)
    log("%s at %g texels/m: reference in %.0f s, Mitsuba's own noise %.2f%% (median)" % (
        name, density, seconds, 100 * ref["mitsuba_rel_noise"]))
    return dict(ref, cached=False)


# ------------------------------------------------------------------------------------------- measure


def error_stats(got, want):
    rel = np.abs(got / want - 1)
    return {"points": int(len(rel)), "median_rel": float(np.median(rel)), "p90_rel": float(np.quantile(rel, 0.9)),
            "bias": float(got.sum() / want.sum() - 1)} if len(rel) else {"points": 0}


def measure(tool, ref, bake_dir):
    """The bake's lightmaps at the reference's points: error over the lit points, and over those on valid
    texels; the share of points on each texel state."""
    pages = {}
    got, states = [], []
    for q in ref["point_list"]:
        if q["page"] not in pages:
            pages[q["page"]] = tool.read_exr(os.path.join(bake_dir, "lightmap-%d.exr" % q["page"]))
        img, state = pages[q["page"]]
        h, w = img.shape[:2]
        u, v = q["uv"]
        got.append(np.mean(tool.bilinear(img, q["uv"])))
        states.append(int(round(state[min(int(v * h), h - 1), min(int(u * w), w - 1)])) if state is not None else 1)
    got, states = np.array(got), np.array(states)
    want = np.array([np.mean(q["mitsuba"]) for q in ref["point_list"]])
    lit = want > 1e-3 * want.max()
    valid = lit & (states == 1)
    return {"lit": error_stats(got[lit], want[lit]), "valid": error_stats(got[valid], want[valid]),
            "state_fraction": {s: float(np.mean(states == k)) for k, s in
                               ((0, "empty"), (1, "valid"), (2, "invalid"), (3, "dilated"))}}


def run_config(tool, kiln, ref, scene_file, density, cfg, args, work):
    """One configuration's bake and its figures (or its error)."""
    bake_dir = tempfile.mkdtemp(prefix="bake-", dir=work)
    try:
        cmd, wall, err = bake(kiln, scene_file, density, args, bake_dir)
        samples = args[args.index("--samples") + 1] if "--samples" in args else None
        row = {"config": cfg["name"], "pipeline": cfg["pipeline"], "command": shown_command(cmd, scene_file),
               "label": ("≤%s spp" if cfg["pipeline"] == "cache" else "%s spp") % samples if samples
               else cfg["name"].split("-", 1)[1], "wall_seconds": wall,
               "load_average_after": os.getloadavg()[0]}
        if err:
            return dict(row, error=err)
        h = geometry_hash(tool, os.path.join(bake_dir, "scene.glb"))
        if h != ref["geometry_hash"]:
            return dict(row, error="scene.glb's geometry or TEXCOORD_1 differ from the reference's atlas (%s, not %s)"
                        % (h[:19], ref["geometry_hash"][:19]))
        try:
            manifest = json.load(open(os.path.join(bake_dir, "bake.json")))
            return dict(row, stats=manifest["stats"], settings=manifest.get("settings"), **measure(tool, ref, bake_dir))
        except (OSError, KeyError, ValueError) as e:
            return dict(row, error="reading its output: %s: %s" % (type(e).__name__, e))
    finally:
        shutil.rmtree(bake_dir, ignore_errors=True)


# ------------------------------------------------------------------------------------------- outputs


def secs(x):
    return "%.2f" % x if x < 10 else "%.1f" % x if x < 100 else "%.0f" % x


def stage_summary(stats):
    """The bake's total seconds and its largest stages (≥ 5% of the total)."""
    total = stats.get("seconds", 0.0)
    big = sorted(((s, v) for s, v in stats.get("stages", {}).items() if v >= 0.05 * total), key=lambda x: -x[1])
    return "%s (%s)" % (secs(total), ", ".join("%s %s" % (s.replace("bake_", ""), secs(v)) for s, v in big))


def pct(x, sign=""):
    return ("%" + sign + ".1f%%") % (100 * x) if x is not None else "–"


def table_row(r):
    """A run's row of the markdown table."""
    if "error" in r:
        return "| %s | %s | failed: %s | | | | | | | |" % (r["config"], secs(r["wall_seconds"]), r["error"])
    lit, val = r["lit"], r["valid"]
    name = r["config"] + (" (%s)" % r["measured"]["date"] if r.get("measured", {}).get("date") else "")
    return "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
        name, secs(r["wall_seconds"]), stage_summary(r["stats"]), pct(lit.get("median_rel")),
        pct(lit.get("p90_rel")), pct(lit.get("bias"), "+"), pct(val.get("median_rel")), pct(val.get("p90_rel")),
        pct(val.get("bias"), "+"), pct(r["state_fraction"]["invalid"]))


def markdown(result):
    meta = result["meta"]
    out = ["# kiln bake: error against Mitsuba 3 as a function of wall time", "",
           "Measured %s on %d cores with `%s`; kiln %s (sha256 %s)." % (
               meta["date"], meta["cores"], meta["command"], meta["kiln"], meta["kiln_sha256"][:12]), "",
           "Lights: `%s`. Error of E (mean of R, G, B) read bilinearly at each point's TEXCOORD_1 against Mitsuba 3"
           " (unbounded depth) over the lit points (Mitsuba's E > 10⁻³ × its largest); *valid* = the points whose"
           " texel is valid (state.Y = 1); bias = Σ kiln ÷ Σ Mitsuba − 1." % " ".join(LIGHTS)]
    for sec in result["scenes"]:
        out += ["", "## %s, %g texels/m" % (sec["scene"], sec["texel_density"]), ""]
        if "error" in sec:
            out.append("Not measured: " + sec["error"])
            continue
        ref = sec["reference"]
        out += ["Reference: %d points, Mitsuba %s at %d samples (%s, %.0f s), its own noise %s (median)." % (
                    ref["points"], ref["mitsuba_variant"], ref["spp"],
                    "cached" if ref["cached"] else "computed in this run", ref["mitsuba_seconds"],
                    pct(ref["mitsuba_rel_noise"])), "",
                "| config | wall s | bake s (largest stages) | median | p90 | bias | valid: median | valid: p90 "
                "| valid: bias | points invalid |",
                "|---|---|---|---|---|---|---|---|---|---|"]
        out += [table_row(r) for r in sec["runs"]]
        if sec["not_run"]:
            out += ["", "Not run (this kiln's `bake --help` lacks their flags): " + ", ".join(sec["not_run"]) + "."]
    return "\n".join(out) + "\n"


def chart(result, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter
    panels = [s for s in result["scenes"] if any("error" not in r for r in s.get("runs", []))]
    if not panels:
        return False
    cols = min(2, len(panels))
    rows = (len(panels) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(6.5 * cols, 4.6 * rows), squeeze=False)
    style = {"path": "o-", "cache": "s-"}
    for ax, sec in zip(axes.flat, panels):
        ok = [r for r in sec["runs"] if "error" not in r]
        for pipeline in dict.fromkeys(r["pipeline"] for r in ok):
            rs = [r for r in ok if r["pipeline"] == pipeline]
            xs, ys = [r["wall_seconds"] for r in rs], [100 * r["lit"]["median_rel"] for r in rs]
            if pipeline == "preset":
                ax.loglog(xs, ys, "*", ms=12, label="presets")
            else:
                ax.loglog(xs, ys, style.get(pipeline, "^-"), label=pipeline)
            for r, x, y in zip(rs, xs, ys):
                ax.annotate(r["label"], (x, y), textcoords="offset points", xytext=(4, 4), fontsize=7)
        noise = 100 * sec["reference"]["mitsuba_rel_noise"]
        ax.axhline(3, ls="--", color="k", lw=1, label="3%")
        ax.axhline(noise, ls=":", color="gray", lw=1, label="Mitsuba's own noise")
        ys = [100 * r["lit"]["median_rel"] for r in ok] + [3, noise]
        ax.set_ylim(0.8 * min(ys), 1.25 * max(ys))
        ax.set_title("%s, %g texels/m" % (sec["scene"], sec["texel_density"]), fontsize=10)
        ax.set_xlabel("kiln bake wall time (s, %d cores)" % result["meta"]["cores"])
        ax.set_ylabel("median relative error of E (%)")
        for axis, unit, subs in ((ax.xaxis, " s", (1, 2, 5)), (ax.yaxis, "%", (1, 1.5, 2, 3, 5, 7))):
            axis.set_major_locator(LogLocator(subs=subs))
            axis.set_major_formatter(FuncFormatter(lambda v, _, unit=unit: "%g%s" % (v, unit)))
            axis.set_minor_formatter(NullFormatter())
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(panels):]:
        ax.axis("off")
    fig.suptitle("kiln bake against Mitsuba 3: median error at %d random points" % result["meta"]["points"],
                 fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return True


# ---------------------------------------------------------------------------------------------- main


def scene_list(a):
    """(name, file, densities) of the scenes to run; shared scenes are skipped when their folder is absent."""
    out = []
    for name, rel, shared, densities in SCENES:
        if a.only and name not in a.only:
            continue
        if shared and not os.path.isdir(a.scenes):
            log("skip %s: the shared scenes folder %s is absent" % (name, a.scenes))
            continue
        f = os.path.join(a.scenes if shared else ROOT, rel)
        if not os.path.exists(f):
            log("skip %s: %s is absent" % (name, f))
            continue
        if a.densities:
            densities = a.densities
        elif a.quick:
            densities = [QUICK_DENSITY[name]]
        out.append((name, f, densities))
    return out


def parse_args():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    names = ", ".join(s[0] for s in SCENES)
    ap.add_argument("--scenes", default=SHARED_SCENES, help="the shared scenes folder (default: ../shared/scenes "
                    "beside the repository); its scenes are skipped when it is absent")
    ap.add_argument("--only", type=lambda s: s.split(","), help="comma-separated scenes to run, of: " + names)
    ap.add_argument("--densities", type=lambda s: [float(x) for x in s.split(",")],
                    help="comma-separated texel densities for every scene run (default: 64 for the Cornell box, "
                    "10 and 20 for the others)")
    ap.add_argument("--merge", action="store_true",
                    help="keep the runs of OUT/error_vs_time.json whose configurations this run does not measure")
    ap.add_argument("--configs", type=lambda s: s.split(","),
                    help="comma-separated configurations or pipelines to run (default: all), of: path, preset, "
                    "cache, " + ", ".join(c["name"] for c in CONFIGS))
    ap.add_argument("--out", help="folder of the results and the cached references (default: bench/bake/results; "
                    "with --quick a temporary folder, so a smoke run never replaces the results)")
    ap.add_argument("--kiln", default=os.path.join(ROOT, "build", "cli", "kiln"),
                    help="the kiln binary (default build/cli/kiln); the run uses a copy made at the start")
    ap.add_argument("--quick", action="store_true", help="a smoke run: 40 points, 256 Mitsuba samples, sample "
                    "counts ÷ 4 (at least 16), texel density 16 (Cornell box) or 2 (others); not a measurement")
    ap.add_argument("--points", type=int, help="reference points per scene and density (default 300)")
    ap.add_argument("--spp", type=int, help="Mitsuba samples per point (default 4096)")
    ap.add_argument("--seed", type=int, default=1, help="seed of the point picker (default 1)")
    ap.add_argument("--mitsuba-job", metavar="JOB", help="internal: compute the Mitsuba reference of a job file "
                    "(the harness runs itself so, under nice)")
    a = ap.parse_args()
    unknown = [n for n in a.only or [] if n not in [s[0] for s in SCENES]]
    if unknown:
        ap.error("unknown scene %s (of: %s)" % (", ".join(unknown), names))
    known = [c["name"] for c in CONFIGS] + [c["pipeline"] for c in CONFIGS]
    unknown = [n for n in a.configs or [] if n not in known]
    if unknown:
        ap.error("unknown configuration %s (of: %s)" % (", ".join(unknown), ", ".join(dict.fromkeys(known))))
    if a.points is None:
        a.points = 40 if a.quick else 300
    if a.spp is None:
        a.spp = 256 if a.quick else 4096
    if a.out is None:
        a.out = tempfile.mkdtemp(prefix="error_vs_time-quick-") if a.quick else os.path.join(ROOT, "bench", "bake",
                                                                                             "results")
    return a


def merge_earlier(result, path):
    """Adds the runs of an earlier error_vs_time.json whose configurations this run did not measure, scene
    by scene, and the scenes it did not measure (each run keeps the date and kiln of the run that made it,
    in its own `measured` field)."""
    if not os.path.exists(path):
        return
    earlier = json.load(open(path))
    stamp = {k: earlier["meta"].get(k) for k in ("date", "kiln_sha256")}
    for old in earlier.get("scenes", []):
        key = (old["scene"], old["texel_density"])
        if key not in {(sec["scene"], sec["texel_density"]) for sec in result["scenes"]}:
            # a scene this run did not measure: kept whole
            for r in old.get("runs", []):
                r.setdefault("measured", stamp)
            result["scenes"].append(old)
            continue
        for sec in result["scenes"]:
            if (sec["scene"], sec["texel_density"]) != key:
                continue
            done = {r["config"] for r in sec["runs"] if "config" in r}
            for r in old.get("runs", []):
                if r.get("config") not in done:
                    r.setdefault("measured", stamp)
                    sec["runs"].append(r)


def main():
    a = parse_args()
    if a.mitsuba_job:
        return mitsuba_job(a.mitsuba_job)
    tool = shared_tool()
    if not os.path.exists(a.kiln):
        sys.exit("error_vs_time: %s is missing: build kiln first (make build)" % a.kiln)
    os.makedirs(a.out, exist_ok=True)
    configs = [c for c in CONFIGS if not a.configs or c["name"] in a.configs or c["pipeline"] in a.configs]
    with tempfile.TemporaryDirectory(prefix="error_vs_time-") as work:
        kiln = os.path.join(work, "kiln")
        shutil.copy2(a.kiln, kiln)
        help_text = subprocess.run([kiln, "bake", "--help"], capture_output=True, text=True).stdout
        meta = {"date": time.strftime("%Y-%m-%d %H:%M"), "command": " ".join(["python3"] + [
            os.path.relpath(sys.argv[0], ROOT)] + sys.argv[1:]), "kiln": shown_path(os.path.abspath(a.kiln)),
            "kiln_sha256": hashlib.sha256(open(kiln, "rb").read()).hexdigest(),
            "machine": platform.processor() or platform.machine(), "cores": os.cpu_count(),
            "load_average_at_start": os.getloadavg(), "points": a.points, "spp": a.spp, "lights": LIGHTS}
        result = {"meta": meta, "scenes": []}
        for name, scene_file, densities in scene_list(a):
            for density in densities:
                sec = {"scene": name, "texel_density": density, "runs": [], "not_run": []}
                result["scenes"].append(sec)
                try:
                    ref = reference(tool, kiln, name, scene_file, density, a, work)
                except (RuntimeError, subprocess.CalledProcessError) as e:
                    sec["error"] = "reference: %s" % e
                    log("%s at %g texels/m: %s" % (name, density, sec["error"]))
                    continue
                sec["reference"] = {k: v for k, v in ref.items() if k != "point_list"}
                for cfg in configs:
                    args = config_args(cfg, help_text)
                    if args is None:
                        sec["not_run"].append(cfg["name"])
                        continue
                    if a.quick:
                        args = quick_args(args)
                    r = run_config(tool, kiln, ref, scene_file, density, cfg, args, work)
                    sec["runs"].append(r)
                    log("%s at %g: %-18s %s" % (name, density, cfg["name"], r["error"] if "error" in r else
                        "%.1f s wall, median %.1f%%, p90 %.1f%%, bias %+.1f%%, %.1f%% of points invalid" % (
                            r["wall_seconds"], 100 * r["lit"]["median_rel"], 100 * r["lit"]["p90_rel"],
                            100 * r["lit"]["bias"], 100 * r["state_fraction"]["invalid"])))
    if a.merge:
        merge_earlier(result, os.path.join(a.out, "error_vs_time.json"))
    with open(os.path.join(a.out, "error_vs_time.json"), "w") as f:
        json.dump(result, f, indent=1)
    with open(os.path.join(a.out, "error_vs_time.md"), "w") as f:
        f.write(markdown(result))
    charted = chart(result, os.path.join(a.out, "error_vs_time_chart.png"))
    log("wrote %s/error_vs_time.json, error_vs_time.md%s" % (a.out, ", error_vs_time_chart.png" if charted else ""))
    print(open(os.path.join(a.out, "error_vs_time.md")).read())


if __name__ == "__main__":
    main()
