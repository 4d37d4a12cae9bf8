#!/usr/bin/env python3
"""An independent reference for the Cornell box: Mitsuba 3's irradiance at kiln's texel points.

bake_bench convergence --dump DIR writes DIR/scene.json (the scene's triangles, albedo, emission) and
DIR/points.csv (the reference bake's texel points, normals and E). This script rebuilds the scene in
Mitsuba 3 (diffuse two-sided BSDFs of the same albedo, area emitters of the same radiance on the front
faces), puts an `irradiancemeter` on a 0.1 mm disk at every sampled point, facing its normal, and renders
E with the path tracer at max_depth = bounces + 1 (max_depth 1 is direct light alone for such a sensor).
It prints JSON: per point kiln's E and Mitsuba's, and their relative RMS difference, which is what the
benchmark reports. Mitsuba's own noise is given too (two seeds).

    pip install mitsuba==3.9.1 drjit==1.5.0     # CPU wheels; the scalar_rgb variant needs nothing else
    python3 bench/bake/mitsuba_reference.py DIR --bounces 3 --points 400 --spp 4096
"""
import argparse
import csv
import json
import math
import os
import sys
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir")
    ap.add_argument("--bounces", type=int, default=3)
    ap.add_argument("--points", type=int, default=400, help="texel points to evaluate, evenly spaced")
    ap.add_argument("--spp", type=int, default=4096)
    a = ap.parse_args()
    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    import numpy as np

    doc = json.load(open(os.path.join(a.dir, "scene.json")))
    # Each instance as a PLY mesh (written by Mitsuba itself) with its BSDF and, if it emits, an area emitter.
    tmp = os.path.join(a.dir, "mitsuba-meshes")
    os.makedirs(tmp, exist_ok=True)
    scene_dict = {"type": "scene", "integrator": {"type": "path", "max_depth": a.bounces + 1}}
    for k, inst in enumerate(doc["instances"]):
        pos = np.array(inst["positions"], dtype=np.float32).reshape(-1, 3)
        idx = np.array(inst["indices"], dtype=np.uint32).reshape(-1, 3)
        mesh = mi.Mesh("m%d" % k, vertex_count=len(pos), face_count=len(idx), has_vertex_normals=False)
        params = mi.traverse(mesh)
        params["vertex_positions"] = pos.ravel()
        params["faces"] = idx.ravel()
        params.update()
        path = os.path.join(tmp, "m%d.ply" % k)
        mesh.write_ply(path)
        entry = {"type": "ply", "filename": path, "face_normals": True,
                 "bsdf": {"type": "twosided", "bsdf": {"type": "diffuse",
                                                       "reflectance": {"type": "rgb", "value": inst["albedo"]}}}}
        if any(e > 0 for e in inst["emission"]):
            entry["emitter"] = {"type": "area", "radiance": {"type": "rgb", "value": inst["emission"]}}
        scene_dict["m%d" % k] = entry
    scene = mi.load_dict(scene_dict)

    rows = list(csv.DictReader(open(os.path.join(a.dir, "points.csv"))))
    step = max(1, len(rows) // a.points)
    rows = rows[::step][: a.points]
    out = []
    t0 = time.time()
    for r in rows:
        p = np.array([float(r["x"]), float(r["y"]), float(r["z"])])
        n = np.array([float(r["nx"]), float(r["ny"]), float(r["nz"])])
        n /= np.linalg.norm(n)
        origin = p + 1e-4 * n
        to_world = mi.ScalarTransform4f.look_at(origin=origin.tolist(), target=(origin + n).tolist(),
                                                up=[0, 1, 0] if abs(n[1]) < 0.9 else [1, 0, 0]).scale(1e-4)
        sensor = mi.load_dict({"type": "disk", "to_world": to_world, "sensor": {
            "type": "irradiancemeter",
            "film": {"type": "hdrfilm", "width": 1, "height": 1, "rfilter": {"type": "box"}, "pixel_format": "rgb"}}})
        vals = []
        for seed in (1, 2):
            img = mi.render(scene, sensor=sensor.sensor(), spp=a.spp, seed=seed)
            vals.append(np.array(img).reshape(-1)[:3])
        e_mi = 0.5 * (vals[0] + vals[1])
        out.append({"texel": int(r["texel"]), "kiln": [float(r["r"]), float(r["g"]), float(r["b"])],
                    "mitsuba": e_mi.tolist(), "mitsuba_seed_diff": (vals[0] - vals[1]).tolist()})
    secs = time.time() - t0
    kiln_g = np.array([o["kiln"][1] for o in out])
    mi_g = np.array([o["mitsuba"][1] for o in out])
    diff = np.array([o["mitsuba_seed_diff"][1] for o in out])
    rel_rms = float(np.sqrt(np.mean((kiln_g - mi_g) ** 2)) / np.mean(mi_g))
    # The noise of the mean of two Mitsuba runs: std(diff)/2.
    mi_noise = float(np.sqrt(np.mean(diff ** 2)) / 2 / np.mean(mi_g))
    mean_ratio = float(np.mean(kiln_g) / np.mean(mi_g))
    # Standard error of that ratio from the per-point differences.
    mean_ratio_se = float(np.std(kiln_g - mi_g) / math.sqrt(len(out)) / np.mean(mi_g))
    json.dump({"points": len(out), "spp": 2 * a.spp, "bounces": a.bounces, "seconds": secs,
               "relative_rms_kiln_vs_mitsuba": rel_rms, "mitsuba_relative_noise": mi_noise,
               "mean_kiln_over_mitsuba": mean_ratio, "mean_ratio_standard_error": mean_ratio_se, "per_point": out}, sys.stdout, indent=1)


if __name__ == "__main__":
    main()
