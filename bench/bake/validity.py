#!/usr/bin/env python3
"""bench/bake: how often kiln's invalid texels are really inside geometry, against Mitsuba 3.

A texel is invalid when kiln judges all its surface points to lie inside geometry (docs/bake.md,
"Validity"); an engine then shows a dilated value there. For each shared level this bakes the scene with
`--quality default` (the lights of error_vs_time.py), draws area-weighted random points on its
lightmapped front faces until N of them fall on invalid texels, and asks Mitsuba 3 (two-sided surfaces,
unbounded depth) for E at those points. An invalid point is *falsely invalid* when Mitsuba finds it lit
above a fifth of the median lit point of the level (the median of error_vs_time.py's cached reference,
or of N random points here). Writes OUT/validity.json and OUT/validity.md.

    /work/venv-mi/bin/python bench/bake/validity.py [--only zdm2,living-room,collision-world]
        [--density 10] [--points 200] [--spp 4096] [--out bench/bake/results]

Needs what error_vs_time.py needs (build/cli/kiln, Mitsuba 3 and ../shared).
"""
import argparse
import json
import os
import shutil
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import error_vs_time as ev  # noqa: E402

LEVELS = [
    ("living-room", "living-room-godot/living_room.glb"),
    ("zdm2", "zdm2-sauerbraten/zdm2.glb"),
    ("collision-world", "collision-world-threejs/collision-world.glb"),
]


def texel_state(tool, bake_dir, q, pages):
    """The state of the texel under a point's TEXCOORD_1."""
    if q["page"] not in pages:
        pages[q["page"]] = tool.read_exr(os.path.join(bake_dir, "lightmap-%d.exr" % q["page"]))
    img, state = pages[q["page"]]
    h, w = img.shape[:2]
    u, v = q["uv"]
    return int(round(state[min(int(v * h), h - 1), min(int(u * w), w - 1)]))


def invalid_points(tool, bake_dir, glb, want, seed):
    """Up to `want` random points on invalid texels, and the share of all points drawn that were."""
    pages, found, drawn = {}, [], 0
    for attempt in range(20):
        pts = ev.pick_points(tool, glb, 20000, seed + attempt)
        drawn += len(pts)
        found += [q for q in pts if texel_state(tool, bake_dir, q, pages) == 2]
        if len(found) >= want:
            break
    return found[:want], len(found) / max(drawn, 1)


def counts(bake_dir):
    stats = json.load(open(os.path.join(bake_dir, "bake.json")))["stats"]
    return {k: stats.get(k) for k in ("texels", "valid_texels", "invalid_texels", "invalid_points", "sample_points")}


def median_lit(tool, kiln_glb, name, density, a, work):
    """The level's median lit E: from error_vs_time's cached reference when there is one."""
    cached = os.path.join(a.out, "reference-%s-%g.json" % (name, density))
    if os.path.exists(cached):
        e = np.array([np.mean(q["mitsuba"]) for q in json.load(open(cached))["point_list"]])
        return float(np.median(e[e > 1e-3 * e.max()])), "cached reference (%d points)" % len(e)
    pts = ev.pick_points(tool, kiln_glb, a.points, a.seed)
    e = np.array(ev.mitsuba_reference(kiln_glb, pts, a.spp, work)["e"]).mean(1)
    return float(np.median(e[e > 1e-3 * e.max()])), "%d random points" % len(pts)


def measure_level(tool, kiln, name, scene_file, a, work):
    bake_dir = os.path.join(work, "bake-" + name)
    cmd, wall, err = ev.bake(kiln, scene_file, a.density, ["--quality", "default"], bake_dir)
    if err:
        return {"level": name, "error": err}
    glb = os.path.join(bake_dir, "scene.glb")
    pts, share = invalid_points(tool, bake_dir, glb, a.points, a.seed)
    row = {"level": name, "command": ev.shown_command(cmd, scene_file), "wall_seconds": wall, **counts(bake_dir),
           "area_share_invalid": share, "invalid_points_measured": len(pts)}
    if not pts:
        return row
    med, med_from = median_lit(tool, glb, name, a.density, a, work)
    t0 = time.perf_counter()
    e = np.array(ev.mitsuba_reference(glb, pts, a.spp, work)["e"]).mean(1)
    lit = e > 0.2 * med
    return dict(row, median_lit=med, median_lit_from=med_from, mitsuba_seconds=time.perf_counter() - t0,
                falsely_invalid=float(lit.mean()), invalid_e_over_median=np.quantile(e / med, [0.5, 0.9]).tolist())


def markdown(rows, a):
    out = ["# kiln bake: invalid texels against Mitsuba 3", "",
           "Measured %s with `%s`: `kiln bake --quality default` at %g texels/m with the lights of "
           "error_vs_time.py; Mitsuba at %d samples per point." % (
               time.strftime("%Y-%m-%d %H:%M"), " ".join(["python3"] + sys.argv), a.density, a.spp), "",
           "*Falsely invalid*: the share of points on invalid texels that Mitsuba (two-sided surfaces) finds lit "
           "above a fifth of the level's median lit point.", "",
           "| level | texels | invalid texels | area on invalid texels | points measured | falsely invalid | "
           "their E ÷ median lit (median, p90) |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        if "error" in r:
            out.append("| %s | %s | | | | | |" % (r["level"], r["error"]))
            continue
        inv = r.get("invalid_texels") or 0
        out.append("| %s | %d | %d (%.2f%%) | %.2f%% | %d | %s | %s |" % (
            r["level"], r["texels"], inv, 100.0 * inv / max(r["texels"], 1), 100 * r["area_share_invalid"],
            r["invalid_points_measured"], "%.0f%%" % (100 * r["falsely_invalid"]) if "falsely_invalid" in r else "—",
            "%.2f, %.2f" % tuple(r["invalid_e_over_median"]) if "invalid_e_over_median" in r else "—"))
    return "\n".join(out) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", type=lambda s: s.split(","))
    ap.add_argument("--density", type=float, default=10.0)
    ap.add_argument("--points", type=int, default=200)
    ap.add_argument("--spp", type=int, default=4096)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--out", default=os.path.join(ev.ROOT, "bench", "bake", "results"))
    a = ap.parse_args()
    tool = ev.shared_tool()
    work = tempfile.mkdtemp(prefix="kiln-validity-")
    kiln = os.path.join(work, "kiln")
    shutil.copy(os.path.join(ev.ROOT, "build", "cli", "kiln"), kiln)
    rows = []
    try:
        for name, rel in LEVELS:
            scene_file = os.path.join(ev.SHARED_SCENES, rel)
            if (a.only and name not in a.only) or not os.path.exists(scene_file):
                continue
            rows.append(measure_level(tool, kiln, name, scene_file, a, work))
            ev.log("validity: %s" % json.dumps(rows[-1]))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    os.makedirs(a.out, exist_ok=True)
    json.dump(rows, open(os.path.join(a.out, "validity.json"), "w"), indent=1)
    open(os.path.join(a.out, "validity.md"), "w").write(markdown(rows, a))
    print(markdown(rows, a))


if __name__ == "__main__":
    main()
