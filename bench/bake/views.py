#!/usr/bin/env python3
"""bench/bake: views from inside the shared levels, and how much of each shows invalid texels.

For each level this bakes the scene with `--quality default` (the lights of error_vs_time.py), then
renders `kiln view --headless` from N cameras at eye height (1.6 m) above floor points of the level's
cached Mitsuba reference (error_vs_time.py's point list), looking level along a random direction: once
with `--mode lit` and once with `--mode invalid`, which paints the pixels of invalid texels pure red.
Only floor points darker than the median floor point are used, so that the cameras stand indoors rather
than on sunlit roofs. Writes OUT/views.json and OUT/views.md (the share of red pixels per view) and
docs/images/bake_views_<level>.png (the lit views, invalid pixels painted red over them).

    /work/venv-mi/bin/python bench/bake/views.py [--only zdm2,living-room] [--views 12] [--density 10]
        [--out bench/bake/results]

Needs build/cli/kiln (with headless EGL: Mesa's llvmpipe), numpy, OpenImageIO, ../shared and the cached
references in OUT (run error_vs_time.py first).
"""
import argparse
import json
import math
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
import OpenImageIO as oiio

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import error_vs_time as ev  # noqa: E402

LEVELS = [
    ("zdm2", "zdm2-sauerbraten/zdm2.glb"),
    ("living-room", "living-room-godot/living_room.glb"),
]
EYE_HEIGHT = 1.6  # metres above the floor point
SIZE = (480, 270)


def read_png(path):
    inp = oiio.ImageInput.open(path)
    if not inp:
        raise RuntimeError("cannot read " + path)
    px = inp.read_image(0, 0, 0, 3, "float")
    inp.close()
    return px


def write_png(path, px):
    out = oiio.ImageOutput.create(path)
    out.open(path, oiio.ImageSpec(px.shape[1], px.shape[0], 3, "uint8"))
    out.write_image(np.ascontiguousarray(px, dtype=np.float32))
    out.close()


def cameras(reference, n, seed):
    """N cameras above the darker half of the reference's floor points, each looking along the horizontal."""
    floors = [q for q in reference["point_list"] if q["n"][1] > 0.95]
    if not floors:
        return []
    median = float(np.median([np.mean(q["mitsuba"]) for q in floors]))
    indoor = [q for q in floors if np.mean(q["mitsuba"]) < median]
    rng = random.Random(seed)
    out = []
    for q in rng.sample(indoor, min(n, len(indoor))):
        eye = [q["p"][0], q["p"][1] + EYE_HEIGHT, q["p"][2]]
        a = rng.uniform(0.0, 2.0 * math.pi)
        target = [eye[0] + math.cos(a), eye[1] - 0.15, eye[2] + math.sin(a)]
        out.append(eye + target + [70.0])
    return out


def render(kiln, bake_dir, camera, mode, path):
    subprocess.run([kiln, "view", bake_dir, "--headless", "-q", "-o", path, "--size", "%dx%d" % SIZE,
                    "--camera", ",".join("%.3f" % v for v in camera), "--mode", mode], check=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", default=ev.SHARED_SCENES)
    ap.add_argument("--only", type=lambda s: s.split(","))
    ap.add_argument("--views", type=int, default=12)
    ap.add_argument("--density", type=float, default=10)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--out", default=os.path.join(ev.ROOT, "bench", "bake", "results"))
    ap.add_argument("--kiln", default=os.path.join(ev.ROOT, "build", "cli", "kiln"))
    a = ap.parse_args()
    images = os.path.join(ev.ROOT, "docs", "images")
    work = tempfile.mkdtemp(prefix="kiln-views-")
    rows = []
    try:
        for name, rel in LEVELS:
            if a.only and name not in a.only:
                continue
            scene = os.path.join(a.scenes, rel)
            ref_path = os.path.join(a.out, "reference-%s-%g.json" % (name, a.density))
            if not os.path.exists(scene) or not os.path.exists(ref_path):
                ev.log("views: %s skipped (no scene or no cached reference %s)" % (name, ref_path))
                continue
            with open(ref_path) as f:
                cams = cameras(json.load(f), a.views, a.seed)
            bake_dir = os.path.join(work, name)
            cmd = [a.kiln, "bake", "-q", scene, "-o", bake_dir] + ev.LIGHTS + [
                "--texel-density", "%g" % a.density, "--quality", "default"]
            subprocess.run(cmd, check=True)
            tiles, views = [], []
            for k, cam in enumerate(cams):
                lit, invalid = os.path.join(work, "lit.png"), os.path.join(work, "invalid.png")
                render(a.kiln, bake_dir, cam, "lit", lit)
                render(a.kiln, bake_dir, cam, "invalid", invalid)
                inv = read_png(invalid)
                red = (inv[:, :, 0] > 0.6) & (inv[:, :, 1] < 0.15) & (inv[:, :, 2] < 0.15)
                tile = read_png(lit)
                tile[red] = (1.0, 0.0, 0.0)
                tiles.append(tile)
                views.append({"camera": cam, "red_share": float(red.mean())})
                ev.log("views: %s view %d: %.2f%% of the pixels on invalid texels" % (name, k, 100 * red.mean()))
            if tiles:
                cols = 4
                while len(tiles) % cols:
                    tiles.append(np.zeros_like(tiles[0]))
                sheet = np.concatenate([np.concatenate(tiles[r:r + cols], axis=1)
                                        for r in range(0, len(tiles), cols)], axis=0)
                write_png(os.path.join(images, "bake_views_%s.png" % name), sheet)
            shares = [v["red_share"] for v in views]
            rows.append({"level": name, "command": " ".join(["kiln"] + cmd[1:3] + ["OUT"] + cmd[5:]),
                         "views": views, "mean_red_share": float(np.mean(shares)) if shares else 0.0,
                         "max_red_share": float(max(shares)) if shares else 0.0})
    finally:
        shutil.rmtree(work, ignore_errors=True)
    stamp = time.strftime("%Y-%m-%d %H:%M")
    with open(os.path.join(a.out, "views.json"), "w") as f:
        json.dump({"measured": stamp, "density": a.density, "levels": rows}, f, indent=1)
    md = ["# kiln bake: views from inside, and the pixels that show invalid texels", "",
          "Measured %s with `python3 bench/bake/views.py --views %d`: `kiln bake --quality default` at %g "
          "texels/m with the lights of error_vs_time.py, then `kiln view --headless --mode invalid` from "
          "cameras %.1f m above the darker half of the level's reference floor points, looking level." % (
              stamp, a.views, a.density, EYE_HEIGHT), "",
          "| level | views | pixels on invalid texels: mean | worst view | picture |", "|---|---|---|---|---|"]
    for r in rows:
        md.append("| %s | %d | %.2f%% | %.2f%% | [views](../../../docs/images/bake_views_%s.png) |" % (
            r["level"], len(r["views"]), 100 * r["mean_red_share"], 100 * r["max_red_share"], r["level"]))
    with open(os.path.join(a.out, "views.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    main()
