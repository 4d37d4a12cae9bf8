#!/usr/bin/env python3
"""Synthetic stress cases for the atlas benchmark, written as small .glb files.

Each case targets a way atlas generators are known to fail (long thin atlases, thousands of tiny charts,
curved surfaces that must be cut or need LSCM):

  thin_strips          300 separate planks 4 m x 0.05 m x 0.02 m, one node each: long thin charts, which
                       make bounding-rectangle packers waste space and give long thin atlases.
  slivers              3000 isolated triangles with aspect ratio 60-200 in one mesh: thousands of tiny
                       charts, needles for the parameterizer, packer throughput.
  one_huge_many_small  a 50 m x 50 m ground plane (50 x 50 quads) plus 500 cubes of 0.2 m, one node each:
                       one chart that takes most of the page next to thousands of tiny ones.
  sphere               a UV sphere, 64 segments x 32 rings, radius 1 m: closed and curved, must be cut.
  grid_bumpy           a 100 x 100 quad height field, 20 m x 20 m, with smooth noise up to ~1.5 m: an open
                       curved surface that a planar projection cannot unfold without stretch (needs LSCM).
  city_block           a 200 m x 200 m ground plane with 150 boxes of 2-20 m standing on it, one node each:
                       one large chart beside 900 rectangles of many sizes (architecture). Its generator is
                       a splitmix64 stream that tests/atlas/atlas_test.cpp repeats, so ctest packs the same
                       boxes.

Only the standard library and numpy. Everything is seeded, so the files are identical from run to run.
The GLB writer gives every mesh its own node (translation only), FLOAT POSITION (with min/max) + NORMAL,
UNSIGNED_INT indices, and one dielectric material (metallicFactor 0), so the files are valid glTF 2.0.

Usage: python3 bench/atlas/make_cases.py [--out bench/atlas/results/cases] [--only NAME]
"""

import argparse
import json
import os
import struct
import sys

import numpy as np

CASES = ("thin_strips", "slivers", "one_huge_many_small", "sphere", "grid_bumpy", "city_block")

# --------------------------------------------------------------------------------------------------
# GLB writer


def write_glb(path, meshes, name="case"):
    """meshes: list of dicts {name, positions (N,3), normals (N,3), indices (M,3), translation (3,)}.

    One node per mesh, all under the default scene. Written to a temporary name and renamed when whole.
    """
    bin_chunks = []
    offset = 0
    buffer_views, accessors, gl_meshes, nodes = [], [], [], []

    def add_view(data, target):
        nonlocal offset
        raw = data.tobytes()
        buffer_views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(raw), "target": target})
        bin_chunks.append(raw)
        offset += len(raw)
        pad = (-offset) % 4
        if pad:
            bin_chunks.append(b"\0" * pad)
            offset += pad
        return len(buffer_views) - 1

    for m in meshes:
        pos = np.ascontiguousarray(m["positions"], dtype=np.float32)
        nrm = np.ascontiguousarray(m["normals"], dtype=np.float32)
        idx = np.ascontiguousarray(m["indices"], dtype=np.uint32).reshape(-1)
        vp = add_view(pos, 34962)
        accessors.append({"bufferView": vp, "componentType": 5126, "count": int(len(pos)), "type": "VEC3",
                          "min": [float(x) for x in pos.min(axis=0)], "max": [float(x) for x in pos.max(axis=0)]})
        ap = len(accessors) - 1
        vn = add_view(nrm, 34962)
        accessors.append({"bufferView": vn, "componentType": 5126, "count": int(len(nrm)), "type": "VEC3"})
        an = len(accessors) - 1
        vi = add_view(idx, 34963)
        accessors.append({"bufferView": vi, "componentType": 5125, "count": int(len(idx)), "type": "SCALAR"})
        ai = len(accessors) - 1
        gl_meshes.append({"name": m["name"], "primitives": [
            {"attributes": {"POSITION": ap, "NORMAL": an}, "indices": ai, "material": 0, "mode": 4}]})
        node = {"name": m["name"], "mesh": len(gl_meshes) - 1}
        t = m.get("translation")
        if t is not None and any(float(x) != 0.0 for x in t):
            node["translation"] = [float(x) for x in t]
        nodes.append(node)

    doc = {
        "asset": {"version": "2.0", "generator": "kiln bench/atlas/make_cases.py"},
        "scene": 0,
        "scenes": [{"name": name, "nodes": list(range(len(nodes)))}],
        "nodes": nodes,
        "meshes": gl_meshes,
        "materials": [{"name": "grey", "pbrMetallicRoughness": {
            "baseColorFactor": [0.8, 0.8, 0.8, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0}}],
        "accessors": accessors,
        "bufferViews": buffer_views,
        "buffers": [{"byteLength": offset}],
    }
    js = json.dumps(doc, separators=(",", ":")).encode("utf-8")
    js += b" " * ((-len(js)) % 4)
    binary = b"".join(bin_chunks)
    total = 12 + 8 + len(js) + 8 + len(binary)
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(struct.pack("<III", 0x46546C67, 2, total))
        f.write(struct.pack("<II", len(js), 0x4E4F534A))
        f.write(js)
        f.write(struct.pack("<II", len(binary), 0x004E4942))
        f.write(binary)
    os.replace(tmp, path)


# --------------------------------------------------------------------------------------------------
# Geometry helpers


def box(sx, sy, sz):
    """An axis-aligned box centred on the origin, flat-shaded: 24 vertices, 12 CCW triangles."""
    hx, hy, hz = sx / 2, sy / 2, sz / 2
    pos, nrm, idx = [], [], []
    # (normal, u axis, v axis): u x v = normal, so (0,1,2),(0,2,3) winds counter-clockwise seen from outside.
    faces = [((1, 0, 0), (0, 0, -1), (0, 1, 0)), ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
             ((0, 1, 0), (1, 0, 0), (0, 0, -1)), ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
             ((0, 0, 1), (1, 0, 0), (0, 1, 0)), ((0, 0, -1), (-1, 0, 0), (0, 1, 0))]
    h = np.array([hx, hy, hz])
    for n, u, v in faces:
        n, u, v = np.array(n, float), np.array(u, float), np.array(v, float)
        c = n * h
        du, dv = u * h, v * h
        base = len(pos)
        for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            pos.append(c + su * du + sv * dv)
            nrm.append(n)
        idx += [(base, base + 1, base + 2), (base, base + 2, base + 3)]
    return np.array(pos), np.array(nrm), np.array(idx)


def rot_y(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def grid_plane(size_x, size_z, nx, nz, height=None):
    """A subdivided plane in XZ facing +Y, centred on the origin; optional height(x, z) -> y."""
    xs = np.linspace(-size_x / 2, size_x / 2, nx + 1)
    zs = np.linspace(-size_z / 2, size_z / 2, nz + 1)
    X, Z = np.meshgrid(xs, zs)  # rows along z
    Y = np.zeros_like(X) if height is None else height(X, Z)
    pos = np.stack([X, Y, Z], axis=-1).reshape(-1, 3)
    r = np.arange(nz)[:, None] * (nx + 1)
    c = np.arange(nx)[None, :]
    a = (r + c).reshape(-1)
    b = a + 1
    d = a + nx + 1
    e = d + 1
    # +Y facing: (a, d, b) and (b, d, e) are counter-clockwise seen from above (x right, z towards viewer).
    idx = np.concatenate([np.stack([a, d, b], 1), np.stack([b, d, e], 1)])
    nrm = vertex_normals(pos, idx)
    return pos, nrm, idx


def vertex_normals(pos, idx):
    p = pos[idx]
    fn = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])  # area-weighted
    n = np.zeros_like(pos)
    for k in range(3):
        np.add.at(n, idx[:, k], fn)
    ln = np.linalg.norm(n, axis=1, keepdims=True)
    ln[ln == 0] = 1
    return n / ln


# --------------------------------------------------------------------------------------------------
# Cases


def case_thin_strips(rng):
    """300 planks 4 x 0.05 x 0.02 m on a 15 x 20 grid of 5 m x 0.6 m cells, jittered, yawed by up to 4
    degrees and rolled about their long axis: they never touch (a 4 m plank yawed 4 degrees spans 0.33 m)."""
    meshes = []
    for k in range(300):
        gx, gz = k % 15, k // 15
        pos, nrm, idx = box(4.0, 0.05, 0.02)
        r = rot_y(np.radians(rng.uniform(-4, 4))) @ rot_x(rng.uniform(0, np.pi))
        pos, nrm = pos @ r.T, nrm @ r.T
        t = (gx * 5.0 + rng.uniform(-0.2, 0.2), rng.uniform(0.0, 2.0), gz * 0.6 + rng.uniform(-0.05, 0.05))
        meshes.append({"name": f"plank_{k:03d}", "positions": pos, "normals": nrm, "indices": idx, "translation": t})
    return meshes


def case_slivers(rng):
    """3000 unconnected triangles, each long edge 0.5-2 m and height = length / U(60, 200) (aspect ratio =
    longest edge / height > 50), randomly oriented, one per cell of a 15 x 15 x 14 lattice of 2.5 m cells."""
    n = 3000
    length = rng.uniform(0.5, 2.0, n)
    height = length / rng.uniform(60, 200, n)
    apex = rng.uniform(0.1, 0.9, n)  # where along the long edge the apex sits
    # Random orthonormal frames (QR of a Gaussian matrix), per triangle.
    q, _ = np.linalg.qr(rng.normal(size=(n, 3, 3)))
    e0, e1 = q[:, :, 0], q[:, :, 1]
    cell = np.stack(np.unravel_index(np.arange(n), (15, 15, 14)), axis=1) * 2.5
    a = cell - 0.5 * length[:, None] * e0
    b = cell + 0.5 * length[:, None] * e0
    c = a + (apex * length)[:, None] * e0 + height[:, None] * e1
    pos = np.stack([a, b, c], axis=1).reshape(-1, 3)
    idx = np.arange(3 * n).reshape(n, 3)
    fn = np.cross(b - a, c - a)
    fn /= np.linalg.norm(fn, axis=1, keepdims=True)
    nrm = np.repeat(fn, 3, axis=0)
    return [{"name": "slivers", "positions": pos, "normals": nrm, "indices": idx, "translation": None}]


def case_one_huge_many_small(rng):
    """A 50 x 50 m ground (50 x 50 quads) and 500 cubes of 0.2 m on a 25 x 20 grid of 2 m cells (jittered
    by up to 0.5 m, yawed at random) standing on it."""
    pos, nrm, idx = grid_plane(50.0, 50.0, 50, 50)
    meshes = [{"name": "ground", "positions": pos, "normals": nrm, "indices": idx, "translation": None}]
    for k in range(500):
        gx, gz = k % 25, k // 25
        p, n, i = box(0.2, 0.2, 0.2)
        r = rot_y(rng.uniform(0, np.pi / 2))
        p, n = p @ r.T, n @ r.T
        t = (-24.0 + gx * 2.0 + rng.uniform(-0.5, 0.5), 0.1, -19.0 + gz * 2.0 + rng.uniform(-0.5, 0.5))
        meshes.append({"name": f"cube_{k:03d}", "positions": p, "normals": n, "indices": i, "translation": t})
    return meshes


def case_sphere(rng):
    """A UV sphere, radius 1 m, 64 segments x 32 rings; the poles are fans (no degenerate triangles)."""
    seg, rings = 64, 32
    verts = [(0.0, 1.0, 0.0)]
    for r in range(1, rings):
        th = np.pi * r / rings
        for s in range(seg):
            ph = 2 * np.pi * s / seg
            verts.append((np.sin(th) * np.cos(ph), np.cos(th), -np.sin(th) * np.sin(ph)))
    verts.append((0.0, -1.0, 0.0))
    pos = np.array(verts)
    south = len(verts) - 1

    def ring(r, s):  # vertex of ring r (1..rings-1), segment s
        return 1 + (r - 1) * seg + (s % seg)

    tris = []
    for s in range(seg):
        tris.append((0, ring(1, s), ring(1, s + 1)))
        tris.append((south, ring(rings - 1, s + 1), ring(rings - 1, s)))
    for r in range(1, rings - 1):
        for s in range(seg):
            a, b = ring(r, s), ring(r, s + 1)
            c, d = ring(r + 1, s), ring(r + 1, s + 1)
            tris += [(a, c, d), (a, d, b)]
    idx = np.array(tris)
    # Make every triangle face outwards (counter-clockwise seen from outside).
    p = pos[idx]
    out = np.einsum("ij,ij->i", np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), p.mean(axis=1)) < 0
    idx[out] = idx[out][:, ::-1]
    return [{"name": "sphere", "positions": pos, "normals": pos.copy(), "indices": idx, "translation": None}]


def case_grid_bumpy(rng):
    """A 20 x 20 m height field, 100 x 100 quads: a sum of random low-frequency sines (amplitude ~1.2 m)
    plus bilinear value noise (~0.3 m) on a 12 x 12 lattice."""
    waves = [(rng.uniform(0.1, 0.5), rng.uniform(0.1, 0.5), rng.uniform(0, 2 * np.pi), rng.uniform(0.2, 0.5))
             for _ in range(4)]
    lattice = rng.uniform(-0.3, 0.3, (13, 13))

    def height(X, Z):
        y = np.zeros_like(X)
        for kx, kz, ph, amp in waves:
            y += amp * np.sin(kx * X + kz * Z + ph)
        gx = (X + 10.0) / 20.0 * 12
        gz = (Z + 10.0) / 20.0 * 12
        ix = np.clip(np.floor(gx).astype(int), 0, 11)
        iz = np.clip(np.floor(gz).astype(int), 0, 11)
        fx, fz = gx - ix, gz - iz
        y += ((1 - fx) * (1 - fz) * lattice[iz, ix] + fx * (1 - fz) * lattice[iz, ix + 1]
              + (1 - fx) * fz * lattice[iz + 1, ix] + fx * fz * lattice[iz + 1, ix + 1])
        return y

    pos, nrm, idx = grid_plane(20.0, 20.0, 100, 100, height)
    return [{"name": "terrain", "positions": pos, "normals": nrm, "indices": idx, "translation": None}]


class SplitMix64:
    """splitmix64 (Steele, Lea, Flood 2014): a generator simple enough to repeat bit for bit in C++."""

    def __init__(self, seed):
        self.state = seed & 0xFFFFFFFFFFFFFFFF

    def next(self):
        self.state = (self.state + 0x9E3779B97F4A7C15) & 0xFFFFFFFFFFFFFFFF
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & 0xFFFFFFFFFFFFFFFF
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & 0xFFFFFFFFFFFFFFFF
        return z ^ (z >> 31)

    def uniform(self, lo, hi):
        return lo + (hi - lo) * ((self.next() >> 11) * (1.0 / (1 << 53)))


def city_block_boxes(seed=20261221, count=150):
    """(width, height, depth, x, z) of each box, metres: sides uniform in 2-20 m, centres uniform over the
    ground less a 10 m border, axis-aligned (they may intersect, as buildings of a kit often do)."""
    rng = SplitMix64(seed)
    boxes = []
    for _ in range(count):
        w, h, d = rng.uniform(2.0, 20.0), rng.uniform(2.0, 20.0), rng.uniform(2.0, 20.0)
        x, z = rng.uniform(-90.0, 90.0), rng.uniform(-90.0, 90.0)
        boxes.append((w, h, d, x, z))
    return boxes


def case_city_block(rng):
    """A 200 x 200 m ground (one quad) and 150 boxes of 2-20 m standing on it (city_block_boxes)."""
    pos, nrm, idx = grid_plane(200.0, 200.0, 1, 1)
    meshes = [{"name": "ground", "positions": pos, "normals": nrm, "indices": idx, "translation": None}]
    for k, (w, h, d, x, z) in enumerate(city_block_boxes()):
        p, n, i = box(w, h, d)
        meshes.append({"name": f"block_{k:03d}", "positions": p, "normals": n, "indices": i,
                       "translation": (x, h / 2, z)})
    return meshes


BUILDERS = {
    "thin_strips": case_thin_strips,
    "slivers": case_slivers,
    "one_huge_many_small": case_one_huge_many_small,
    "sphere": case_sphere,
    "grid_bumpy": case_grid_bumpy,
    "city_block": case_city_block,
}


def make_case(name, out_dir):
    """Write OUT_DIR/NAME.glb (seeded, deterministic) and return its path."""
    os.makedirs(out_dir, exist_ok=True)
    rng = np.random.default_rng(abs(hash_name(name)))
    meshes = BUILDERS[name](rng)
    path = os.path.join(out_dir, name + ".glb")
    write_glb(path, meshes, name)
    return path


def hash_name(name):
    # Python's hash() of str is salted per process: use a stable one so the cases never change.
    h = 1469598103934665603
    for ch in name.encode():
        h = ((h ^ ch) * 1099511628211) & 0xFFFFFFFF
    return h


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join("bench", "atlas", "results", "cases"))
    ap.add_argument("--only", choices=CASES)
    args = ap.parse_args(argv)
    for name in CASES:
        if args.only and name != args.only:
            continue
        path = make_case(name, args.out)
        print(f"{name}: {path} ({os.path.getsize(path)} bytes)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
