#!/usr/bin/env python3
"""Benchmark kiln's two atlas packers (kd-tree, horizon) against xatlas on the same world-space meshes,
the same page size and the same padding.

    python3 bench/atlas/bench_atlas.py [--kiln build/cli/kiln] [--resolution 1024] [--padding 2]
        [--out bench/atlas/results] [--cases all|real|synthetic] [--only NAME] [--no-cache]

For each case:

- kiln, per packer: `kiln atlas SCENE -o OUT/NAME-PACKER.glb --resolution R --padding P
  --packer kdtree|horizon --report OUT/NAME-PACKER.json --quiet`, timed as the wall clock of the process
  (loading and writing the scene included), the least of --repeats runs (the output is the same each
  time; its report's build_atlas() time is the least too). The UVs are read back from the .glb.
- xatlas (PyPI bindings), one add_mesh per lightmapped instance (node x primitive) in world space, so that,
  as in kiln, every instance has its own charts:
    * "xatlas-fit": PackOptions(resolution=R, padding=P, texels_per_unit=t) with t searched by bisection for
      the largest value whose atlas is ONE R x R page (atlas_count == 1, width and height <= R, and no chart
      shrunk to fit: delivered density >= 0.95 t). The time is that run's generate() alone; the time of the
      whole search is reported too.
    * "xatlas-default": ChartOptions() and PackOptions() defaults with only resolution = R (so padding 0 and
      an atlas size that xatlas estimates near R). The issue's speed target is kiln's wall time <= this
      run's generate() time, the least of --repeats runs as kiln's (one run when it takes over 5 s).
- The quality figures are computed here from the UVs of every tool, never taken from kiln's report (which
  gives only the chart count, the page count and kiln's time per stage): delivered texel density,
  utilization, L2 / L-infinity stretch (Sander et al. 2001), flipped triangles, overlapping texels and
  padding violations (conservative rasterization). README.md says how each figure is computed.

- Paired timing (--paired N, default 7; the issue's five scenes): N rounds, each one xatlas-default
  generate() (in a child process that loaded the scene once) and then one `kiln atlas --packer horizon`
  process (its report's build_atlas() time), so that
  both tools are timed at the same moments of a run on a noisy machine. Reported: the least and the median
  of each, the ratio of the least, and the median of the rounds' ratios (kiln / xatlas).

Writes OUT/results.json, OUT/table.md, OUT/utilization_vs_time.png, OUT/atlas_cases.png (the layouts of
page 0) and OUT/layouts/*.png. xatlas results are cached per case + resolution + padding + scene content in
OUT/xatlas_cache.json (--no-cache recomputes them).
"""

import argparse
import base64
import datetime
import hashlib
import json
import math
import os
import platform
import re
import struct
import statistics
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import make_cases  # noqa: E402  (beside this file)

BENCH_VERSION = 3  # bump when a figure's definition changes: invalidates the xatlas cache

# name -> path relative to the scenes folder (../shared/scenes from the repository root).
REAL_CASES = {
    "zdm2": "zdm2-sauerbraten/zdm2.glb",
    "living_room": "living-room-godot/living_room.glb",
    "collision_world": "collision-world-threejs/collision-world.glb",
    "spot": "meshes/spot/spot.glb",
    "bunny": "meshes/stanford-bunny/stanford-bunny.glb",
    "cornell_box": "cornell-box-mcguire/CornellBox-Original.glb",
    "teapot": "meshes/teapot/teapot.glb",
}
TARGET_SET = ("zdm2", "living_room", "collision_world", "spot", "bunny")  # the issue's five scenes
SYNTHETIC_CASES = make_cases.CASES
# kiln configurations: name -> extra arguments. "horizon-fast" is the horizon packer without the
# refinement after the density search (--pack-retries 0): the speed end of its trade-off.
PACKERS = {"kdtree": ["--packer", "kdtree"], "horizon": ["--packer", "horizon"],
           "horizon-fast": ["--packer", "horizon", "--pack-retries", "0"]}
TOOLS = ("kiln-kdtree", "kiln-horizon", "kiln-horizon-fast", "xatlas-fit", "xatlas-default")
DEFAULT_KILN = os.path.join("build", "cli", "kiln")
DEFAULT_OUT = os.path.join("bench", "atlas", "results")


def log(msg):
    print(msg, file=sys.stderr, flush=True)


# ==================================================================================================
# glTF reading (just what the benchmark needs: triangles in world space, TEXCOORD_1, kiln's extras)

COMPONENT = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
NORMALIZE = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}
NCOMP = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}


class GltfError(Exception):
    pass


def load_gltf_document(path):
    """Returns (json document, list of buffers as bytes). .glb: 12-byte header, JSON chunk, BIN chunk."""
    with open(path, "rb") as f:
        data = f.read()
    buffers = []
    if data[:4] == b"glTF":
        version, length = struct.unpack_from("<II", data, 4)
        if version != 2:
            raise GltfError(f"{path}: glTF version {version}, expected 2")
        pos, doc, bin_chunk = 12, None, None
        while pos + 8 <= min(length, len(data)):
            clen, ctype = struct.unpack_from("<II", data, pos)
            chunk = data[pos + 8:pos + 8 + clen]
            if ctype == 0x4E4F534A:
                doc = json.loads(chunk.decode("utf-8"))
            elif ctype == 0x004E4942 and bin_chunk is None:
                bin_chunk = chunk
            pos += 8 + clen + ((-clen) % 4)
        if doc is None:
            raise GltfError(f"{path}: no JSON chunk")
    else:
        doc, bin_chunk = json.loads(data.decode("utf-8")), None
    for i, b in enumerate(doc.get("buffers", [])):
        uri = b.get("uri")
        if uri is None:
            if bin_chunk is None:
                raise GltfError(f"{path}: buffer {i} has no uri and there is no BIN chunk")
            buffers.append(bin_chunk)
        elif uri.startswith("data:"):
            buffers.append(base64.b64decode(uri.split(",", 1)[1]))
        else:
            with open(os.path.join(os.path.dirname(path), uri.replace("%20", " ")), "rb") as f:
                buffers.append(f.read())
    return doc, buffers


def read_accessor(doc, buffers, index):
    """Accessor `index` as a float64 (count, ncomp) array (normalized integers mapped per glTF §3.11),
    or the raw integers for index accessors. Handles byteStride, sparse accessors and missing bufferViews."""
    acc = doc["accessors"][index]
    ct, count, ncomp = acc["componentType"], acc["count"], NCOMP[acc["type"]]
    dt = np.dtype(COMPONENT[ct]).newbyteorder("<")
    if "bufferView" in acc:
        bv = doc["bufferViews"][acc["bufferView"]]
        buf = buffers[bv["buffer"]]
        offset = bv.get("byteOffset", 0) + acc.get("byteOffset", 0)
        stride = bv.get("byteStride") or dt.itemsize * ncomp
        if count and offset + stride * (count - 1) + dt.itemsize * ncomp > len(buf):
            raise GltfError(f"accessor {index} runs past its buffer")
        arr = np.ndarray((count, ncomp), dtype=dt, buffer=buf, offset=offset,
                         strides=(stride, dt.itemsize)).copy()
    else:
        arr = np.zeros((count, ncomp), dtype=dt)
    sp = acc.get("sparse")
    if sp:
        si, sv = sp["indices"], sp["values"]
        idt = np.dtype(COMPONENT[si["componentType"]]).newbyteorder("<")
        ibv, vbv = doc["bufferViews"][si["bufferView"]], doc["bufferViews"][sv["bufferView"]]
        ind = np.frombuffer(buffers[ibv["buffer"]], dtype=idt, count=sp["count"],
                            offset=ibv.get("byteOffset", 0) + si.get("byteOffset", 0))
        val = np.frombuffer(buffers[vbv["buffer"]], dtype=dt, count=sp["count"] * ncomp,
                            offset=vbv.get("byteOffset", 0) + sv.get("byteOffset", 0)).reshape(-1, ncomp)
        arr[ind.astype(np.int64)] = val
    if ct == 5126:
        return arr.astype(np.float64)
    if acc.get("normalized"):
        return np.maximum(arr.astype(np.float64) / NORMALIZE[ct], -1.0)
    return arr.astype(np.int64) if ncomp == 1 else arr.astype(np.float64)


def quat_matrix(q):
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def node_matrix(node):
    if "matrix" in node:
        return np.array(node["matrix"], dtype=np.float64).reshape(4, 4).T  # column-major
    m = np.eye(4)
    s = np.array(node.get("scale", [1, 1, 1]), dtype=np.float64)
    r = quat_matrix(node.get("rotation", [0, 0, 0, 1]))
    m[:3, :3] = r * s[None, :]  # R @ diag(S)
    m[:3, 3] = node.get("translation", [0, 0, 0])
    return m


def primitive_triangles(doc, buffers, prim):
    """(M, 3) int64 triangle list of a primitive, or None for points/lines. Strips and fans become lists
    (glTF 2.0 §3.7.2.1); their degenerate joining triangles are dropped, as kiln does."""
    mode = prim.get("mode", 4)
    if mode not in (4, 5, 6):
        return None
    if "indices" in prim:
        idx = read_accessor(doc, buffers, prim["indices"]).reshape(-1)
    else:
        idx = np.arange(doc["accessors"][prim["attributes"]["POSITION"]]["count"], dtype=np.int64)
    if mode == 4:
        return idx[:len(idx) // 3 * 3].reshape(-1, 3)
    n = len(idx) - 2
    if n <= 0:
        return np.zeros((0, 3), dtype=np.int64)
    i = np.arange(n)
    if mode == 5:
        tri = np.stack([idx[i], idx[i + 1 + i % 2], idx[i + 2 - i % 2]], axis=1)
    else:
        tri = np.stack([idx[i + 1], idx[i + 2], np.full(n, idx[0])], axis=1)
    keep = (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])
    return tri[keep]


def load_instances(path, want_uv1=False):
    """Every (node, primitive) with triangles of the default scene (else scene 0, else every root node), in
    world space. Returns (instances, document). Each instance: dict(node, mesh, primitive, name, positions
    (N,3) float64 world, triangles (M,3) int64, lightmapped, scale, page, uv1 (N,2) or None)."""
    doc, buffers = load_gltf_document(path)
    nodes = doc.get("nodes", [])
    scenes = doc.get("scenes", [])
    if scenes:
        roots = scenes[doc.get("scene", 0)].get("nodes", [])
    else:
        children = {c for n in nodes for c in n.get("children", [])}
        roots = [i for i in range(len(nodes)) if i not in children]
    out = []
    stack = [(r, np.eye(4), True, 1.0) for r in reversed(roots)]
    seen = 0
    while stack:
        ni, parent, lightmapped, scale = stack.pop()
        seen += 1
        if seen > 1_000_000:
            raise GltfError(f"{path}: node hierarchy has a cycle")
        node = nodes[ni]
        world = parent @ node_matrix(node)
        kx = (node.get("extras") or {}).get("kiln") if isinstance(node.get("extras"), dict) else None
        if isinstance(kx, dict):
            if kx.get("lightmap") is False:
                lightmapped = False
            s = kx.get("scale")
            if isinstance(s, (int, float)) and s > 0:
                scale *= float(s)
        if "mesh" in node:
            mirrored = np.linalg.det(world[:3, :3]) < 0
            for pi, prim in enumerate(doc["meshes"][node["mesh"]].get("primitives", [])):
                attrs = prim.get("attributes", {})
                if "POSITION" not in attrs:
                    continue
                tri = primitive_triangles(doc, buffers, prim)
                if tri is None or len(tri) == 0:
                    continue
                local = read_accessor(doc, buffers, attrs["POSITION"])[:, :3]
                if tri.max() >= len(local) or tri.min() < 0:
                    raise GltfError(f"{path}: mesh {node['mesh']} primitive {pi}: index out of range")
                pos = local @ world[:3, :3].T + world[:3, 3]
                if mirrored:  # keep front faces counter-clockwise, as kiln does
                    tri = tri[:, [0, 2, 1]]
                uv1 = None
                if want_uv1 and "TEXCOORD_1" in attrs:
                    uv1 = read_accessor(doc, buffers, attrs["TEXCOORD_1"])[:, :2]
                pk = (prim.get("extras") or {}).get("kiln") if isinstance(prim.get("extras"), dict) else None
                page = int(pk.get("page", 0)) if isinstance(pk, dict) else 0
                out.append({"node": ni, "mesh": node["mesh"], "primitive": pi, "name": node.get("name", ""),
                            "positions": pos, "triangles": tri, "lightmapped": lightmapped, "scale": scale,
                            "page": page, "uv1": uv1})
        for c in reversed(node.get("children", [])):
            stack.append((c, world, lightmapped, scale))
    return out, doc


# ==================================================================================================
# Quality figures, computed from (world positions, UVs in texels, page) per triangle corner


def uv_components(inst_id, pos, uv_raw):
    """Chart labels per triangle: connected components of triangles that share a UV-space vertex, i.e. a
    corner with the same instance, the same position and the same UV (bit for bit). pos: (M,3,3), uv_raw:
    (M,3,2) as read from the file (before any scaling), inst_id: (M,). Returns (labels (M,), count)."""
    m = len(pos)
    if m == 0:
        return np.zeros(0, dtype=np.int64), 0
    key = np.concatenate([np.repeat(inst_id.astype(np.float64), 3)[:, None],
                          pos.reshape(-1, 3).astype(np.float64) + 0.0,
                          uv_raw.reshape(-1, 2).astype(np.float64) + 0.0], axis=1)  # + 0.0: -0 == 0
    key = np.ascontiguousarray(key).view(np.dtype((np.void, key.dtype.itemsize * key.shape[1]))).reshape(-1)
    _, vid = np.unique(key, return_inverse=True)
    vid = vid.reshape(m, 3)
    n = int(vid.max()) + 1
    # Union-find by min-label hooking and pointer jumping, vectorized (each round halves the forest depth).
    parent = np.arange(n)
    eu = np.concatenate([vid[:, 0], vid[:, 0]])
    ev = np.concatenate([vid[:, 1], vid[:, 2]])
    while True:
        pu, pv = parent[eu], parent[ev]
        diff = pu != pv
        if not diff.any():
            break
        lo, hi = np.minimum(pu[diff], pv[diff]), np.maximum(pu[diff], pv[diff])
        np.minimum.at(parent, hi, lo)
        while True:
            pp = parent[parent]
            if np.array_equal(pp, parent):
                break
            parent = pp
    _, labels = np.unique(parent[vid[:, 0]], return_inverse=True)
    return labels.reshape(-1), int(labels.max()) + 1


def rasterize_footprints(uv, page, labels, width, height, max_pairs=6_000_000):
    """Conservative texel footprint: texel (i, j) of a page belongs to a triangle when the closed square
    [i, i+1] x [j, j+1] (in texels) intersects the closed triangle. Exact, row by row: the triangle cut by
    the closed slab j <= y <= j+1 is convex, so it meets the square iff its x-extent meets [i, i+1]; that
    extent is reached at a vertex inside the slab or where an edge crosses y = j or y = j+1.

    Returns the sorted unique int64 keys texel * n_labels + label, texel = (page * H + j) * W + i."""
    n_lab = int(labels.max()) + 1 if len(labels) else 1
    x, y = uv[:, :, 0], uv[:, :, 1]
    j0 = np.maximum(np.ceil(y.min(axis=1)).astype(np.int64) - 1, 0)
    j1 = np.minimum(np.floor(y.max(axis=1)).astype(np.int64), height - 1)
    rows = np.maximum(j1 - j0 + 1, 0)
    # Chunks of triangles whose rows and (estimated) spans stay under max_pairs.
    est = rows * (np.ceil(x.max(axis=1) - x.min(axis=1)).astype(np.int64) + 2)
    bounds = [0]
    acc = 0
    for k, e in enumerate(est):
        acc += int(e)
        if acc > max_pairs:
            bounds.append(k + 1)
            acc = 0
    if bounds[-1] != len(est):
        bounds.append(len(est))
    keys = []
    for a, b in zip(bounds[:-1], bounds[1:]):
        r = rows[a:b]
        if r.sum() == 0:
            continue
        t = np.repeat(np.arange(a, b), r)
        j = np.repeat(j0[a:b], r) + (np.arange(len(t)) - np.repeat(np.cumsum(r) - r, r))
        tx, ty = x[t], y[t]
        lo_y, hi_y = j.astype(np.float64), j.astype(np.float64) + 1.0
        xmin = np.full(len(t), np.inf)
        xmax = np.full(len(t), -np.inf)
        for k in range(3):  # vertices inside the slab
            inside = (ty[:, k] >= lo_y) & (ty[:, k] <= hi_y)
            xmin = np.where(inside, np.minimum(xmin, tx[:, k]), xmin)
            xmax = np.where(inside, np.maximum(xmax, tx[:, k]), xmax)
        for k in range(3):  # edge crossings of the slab's two boundary lines
            ya, yb, xa, xb = ty[:, k], ty[:, (k + 1) % 3], tx[:, k], tx[:, (k + 1) % 3]
            dy = yb - ya
            ok_dy = dy != 0
            safe = np.where(ok_dy, dy, 1.0)
            for level in (lo_y, hi_y):
                cross = ok_dy & (np.minimum(ya, yb) <= level) & (level <= np.maximum(ya, yb))
                xc = xa + (level - ya) * (xb - xa) / safe
                xmin = np.where(cross, np.minimum(xmin, xc), xmin)
                xmax = np.where(cross, np.maximum(xmax, xc), xmax)
        valid = np.isfinite(xmin)
        i0 = np.maximum(np.ceil(xmin[valid]).astype(np.int64) - 1, 0)
        i1 = np.minimum(np.floor(xmax[valid]).astype(np.int64), width - 1)
        n = np.maximum(i1 - i0 + 1, 0)
        tv, jv = t[valid], j[valid]
        ts = np.repeat(tv, n)
        i = np.repeat(i0, n) + (np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n))
        js = np.repeat(jv, n)
        texel = (page[ts].astype(np.int64) * height + js) * width + i
        keys.append(np.unique(texel * n_lab + labels[ts]))
    if not keys:
        return np.zeros(0, dtype=np.int64), n_lab
    return np.unique(np.concatenate(keys)), n_lab


def sliding(img, radius, op, fill):
    """Chebyshev-radius min or max filter (a (2r+1)^2 square window), separable."""
    if radius <= 0:
        return img
    h, w = img.shape
    p = np.pad(img, radius, constant_values=fill)
    rows = p[0:h, :].copy()
    for s in range(1, 2 * radius + 1):
        rows = op(rows, p[s:s + h, :])
    out = rows[:, 0:w].copy()
    for s in range(1, 2 * radius + 1):
        out = op(out, rows[:, s:s + w])
    return out


def overlap_and_padding(keys, n_lab, pages, width, height, padding):
    """From the unique (texel, chart) keys: overlap texels (covered by >= 2 charts), padding-violation texels
    (covered by a chart while another chart covers a texel within Chebyshev distance `padding`; overlap
    texels count too), covered texels, and the page images of the smallest label (-1 = empty)."""
    texel = keys // n_lab
    lab = keys % n_lab
    uniq, first, counts = np.unique(texel, return_index=True, return_counts=True)
    overlap = int((counts >= 2).sum())
    big = np.int64(n_lab + 1)
    img_min = np.full(pages * height * width, big, dtype=np.int64)
    img_max = np.full(pages * height * width, -1, dtype=np.int64)
    img_min[uniq] = lab[first]  # keys are sorted: first per texel = smallest label, last = largest
    img_max[uniq] = lab[first + counts - 1]
    img_min = img_min.reshape(pages, height, width)
    img_max = img_max.reshape(pages, height, width)
    viol = np.zeros(len(keys), dtype=bool)
    for p in range(pages):
        dmin = sliding(img_min[p], padding, np.minimum, big).reshape(-1)
        dmax = sliding(img_max[p], padding, np.maximum, -1).reshape(-1)
        sel = (texel // (height * width)) == p
        t_local = texel[sel] % (height * width)
        viol[sel] = (dmin[t_local] < lab[sel]) | (dmax[t_local] > lab[sel])
    violating = int(len(np.unique(texel[viol])))
    img_min[img_min == big] = -1
    return overlap, violating, int(len(uniq)), img_min, counts, uniq


def compute_figures(pos, uv_texels, uv_raw, page, inst_id, width, height, pages, padding,
                    layout_path=None, title=None):
    """All quality figures of one atlas. pos (M,3,3) metres, uv_texels (M,3,2), uv_raw (M,3,2) as read,
    page (M,), inst_id (M,). See README.md for the definitions."""
    f = {}
    e1, e2 = pos[:, 1] - pos[:, 0], pos[:, 2] - pos[:, 0]
    area3 = 0.5 * np.linalg.norm(np.cross(e1, e2), axis=1)
    t1, t2 = uv_texels[:, 1] - uv_texels[:, 0], uv_texels[:, 2] - uv_texels[:, 0]
    det = t1[:, 0] * t2[:, 1] - t1[:, 1] * t2[:, 0]  # 2 x signed UV area, texels^2
    area_uv = 0.5 * np.abs(det)
    # Degenerate in 3D as `kiln info` counts them: two equal corners, or area <= (1e-7 x bounds diagonal)^2.
    diag = float(np.linalg.norm(np.ptp(pos.reshape(-1, 3), axis=0))) if len(pos) else 1.0
    same = ((pos[:, 0] == pos[:, 1]).all(1) | (pos[:, 1] == pos[:, 2]).all(1) | (pos[:, 0] == pos[:, 2]).all(1))
    ok3 = ~same & (area3 > (1e-7 * diag) ** 2)
    # Collapsed in UV: height below 1e-3 texel (float32 UVs resolve ~6e-5 texel on a 1024 page), i.e. a
    # segment or a point. Such triangles cover no texel area and their stretch is not defined.
    longest = np.sqrt(np.max([(t1 ** 2).sum(1), (t2 ** 2).sum(1), ((t2 - t1) ** 2).sum(1)], axis=0))
    okuv = 2.0 * area_uv > 1e-3 * longest
    f["triangles"] = int(len(pos))
    f["degenerate_3d_triangles"] = int((~ok3).sum())
    f["collapsed_uv_triangles"] = int((ok3 & ~okuv).sum())
    sum3 = float(area3.sum())
    f["collapsed_uv_area_fraction"] = float(area3[ok3 & ~okuv].sum() / sum3) if sum3 > 0 else 0.0
    out_of_page = ((uv_texels[..., 0] < -1e-3) | (uv_texels[..., 0] > width + 1e-3) |
                   (uv_texels[..., 1] < -1e-3) | (uv_texels[..., 1] > height + 1e-3)).any(axis=1)
    f["out_of_page_triangles"] = int(out_of_page.sum())
    sumuv = float(area_uv.sum())
    f["area_3d_m2"] = sum3
    f["area_uv_texels2"] = sumuv
    density = math.sqrt(sumuv / sum3) if sum3 > 0 else 0.0
    f["texel_density"] = density
    f["utilization"] = sumuv / (pages * width * height) if pages else 0.0

    # Stretch (Sander, Snyder, Gortler, Hoppe 2001): Jacobian of texture (metres = texels / density) ->
    # surface, S_s = dq/ds, S_t = dq/dt; a = S_s.S_s, b = S_s.S_t, c = S_t.S_t; Gamma^2, gamma^2 =
    # ((a + c) +- sqrt((a - c)^2 + 4 b^2)) / 2; L2 = sqrt((a + c) / 2); L-inf = Gamma.
    v = ok3 & okuv
    if v.any() and density > 0:
        d = det[v] / density ** 2
        a1, a2 = t1[v] / density, t2[v] / density
        ss = (e1[v] * a2[:, 1:2] - e2[v] * a1[:, 1:2]) / d[:, None]
        st = (e2[v] * a1[:, 0:1] - e1[v] * a2[:, 0:1]) / d[:, None]
        a = np.einsum("ij,ij->i", ss, ss)
        b = np.einsum("ij,ij->i", ss, st)
        c = np.einsum("ij,ij->i", st, st)
        big_sv = np.sqrt(np.maximum(0.5 * ((a + c) + np.sqrt((a - c) ** 2 + 4 * b * b)), 0.0))
        l2sq = 0.5 * (a + c)
        w = area3[v]
        f["stretch_l2"] = float(math.sqrt(float((l2sq * w).sum() / w.sum())))
        f["stretch_linf"] = float(big_sv.max())
    else:
        f["stretch_l2"] = f["stretch_linf"] = None

    # Charts from UV connectivity; flipped = triangles whose UV winding is against their chart's majority.
    labels, n_comp = uv_components(inst_id, pos, uv_raw)
    f["uv_components"] = int(len(np.unique(labels[okuv]))) if n_comp else 0  # those with some UV area
    if n_comp:
        pos_w = np.bincount(labels, weights=(okuv & (det > 0)).astype(np.float64), minlength=n_comp)
        neg_w = np.bincount(labels, weights=(okuv & (det < 0)).astype(np.float64), minlength=n_comp)
        f["flipped_triangles"] = int(np.minimum(pos_w, neg_w).sum())
        f["negative_area_triangles"] = int(neg_w.sum())
        majority_neg = neg_w > pos_w
        f["mirrored_charts"] = int(min(majority_neg.sum(), (~majority_neg).sum()))
    else:
        f["flipped_triangles"] = f["negative_area_triangles"] = f["mirrored_charts"] = 0

    # Overlaps and padding violations from the conservative footprints.
    # Collapsed triangles are left out: a segment or point covers no texel area (xatlas, for one, puts the
    # faces it ignores at UV (0, 0), which would otherwise "overlap" in texel (0, 0)).
    keys, n_lab = rasterize_footprints(uv_texels[okuv], page[okuv], labels[okuv], width, height)
    overlap, violating, covered, img, counts, uniq = overlap_and_padding(keys, n_lab, pages, width, height,
                                                                         padding)
    f["overlap_texels"] = overlap
    f["padding_violation_texels"] = violating
    f["covered_texels"] = covered
    f["coverage"] = covered / (pages * width * height) if pages else 0.0
    if layout_path:
        try:
            save_layout(layout_path, img, counts, uniq, width, height, title)
            f["layout_png"] = os.path.basename(layout_path)
        except Exception as exc:  # a picture is never worth failing the benchmark for
            log(f"  layout image failed: {exc}")
    return f


def save_layout(path, img, counts, uniq, width, height, title):
    """Page 0, one colour per chart, overlaps in red, at most 512 pixels wide."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    lab = img[0]
    rng = np.random.default_rng(7)
    colours = rng.uniform(0.35, 0.95, (int(lab.max()) + 2, 3))
    rgb = np.where(lab[..., None] >= 0, colours[np.maximum(lab, 0)], 0.08)
    over = uniq[counts >= 2]
    over = over[over < width * height]
    rgb.reshape(-1, 3)[over] = (1.0, 0.0, 0.0)
    step = max(1, int(math.ceil(max(width, height) / 512)))
    plt.imsave(path, rgb[::step, ::step].astype(np.float32))


def gather(instances, uv_of, page_of, width, height):
    """Concatenate instances into per-triangle arrays: pos (M,3,3), uv texels, raw uv, page, instance id."""
    P, U, R, G, I = [], [], [], [], []
    for k, inst in enumerate(instances):
        tri = inst["triangles"]
        uv = uv_of(inst)
        P.append(inst["positions"][tri])
        R.append(uv[tri])
        U.append(uv[tri].astype(np.float64) * (width, height))
        G.append(np.broadcast_to(np.asarray(page_of(inst), dtype=np.int64), (len(tri),)))
        I.append(np.full(len(tri), k, dtype=np.int64))
    if not P:
        z = np.zeros((0, 3, 3))
        return z, np.zeros((0, 3, 2)), np.zeros((0, 3, 2)), np.zeros(0, np.int64), np.zeros(0, np.int64)
    return (np.concatenate(P), np.concatenate(U), np.concatenate(R), np.concatenate(G), np.concatenate(I))


# ==================================================================================================
# xatlas


def xatlas_generate(instances, resolution, padding=None, texels_per_unit=None):
    """One xatlas run. padding/texels_per_unit None = xatlas's defaults. Returns (atlas, seconds of
    generate(), seconds of add_mesh)."""
    import xatlas
    atlas = xatlas.Atlas()
    t0 = time.perf_counter()
    for inst in instances:
        atlas.add_mesh(np.ascontiguousarray(inst["positions"], dtype=np.float32),
                       np.ascontiguousarray(inst["triangles"], dtype=np.uint32))
    t_add = time.perf_counter() - t0
    co, po = xatlas.ChartOptions(), xatlas.PackOptions()
    po.resolution = resolution
    if padding is not None:
        po.padding = padding
    if texels_per_unit is not None:
        po.texels_per_unit = float(texels_per_unit)
    t0 = time.perf_counter()
    atlas.generate(co, po)
    return atlas, time.perf_counter() - t0, t_add


def xatlas_output(atlas, instances):
    """Output meshes as instance-like dicts (positions = input positions through xatlas's vertex map, uv1 in
    [0,1] as returned) and the atlas index per triangle."""
    outs = []
    for m in range(atlas.mesh_count):
        vmap, idx, uv = atlas.get_mesh(m)
        src = instances[m]
        tri = idx.reshape(-1, 3).astype(np.int64)
        page = np.zeros(len(tri), dtype=np.int64)
        for c in range(atlas.get_mesh_chart_count(m)):
            ch = atlas.get_mesh_chart(m, c)
            faces = np.asarray(ch.faces, dtype=np.int64)
            page[faces[faces < len(tri)]] = ch.atlas_index
        outs.append({"positions": src["positions"][vmap.astype(np.int64)], "triangles": tri,
                     "uv1": uv.astype(np.float32), "page_per_tri": page})
    return outs


def xatlas_density(atlas, instances):
    num = den = 0.0
    for m in range(atlas.mesh_count):
        vmap, idx, uv = atlas.get_mesh(m)
        t = idx.reshape(-1, 3).astype(np.int64)
        u = uv.astype(np.float64) * (atlas.width, atlas.height)
        q = u[t]
        e1, e2 = q[:, 1] - q[:, 0], q[:, 2] - q[:, 0]
        num += 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]).sum()
        p = instances[m]["positions"][vmap.astype(np.int64)][t]
        den += 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()
    return math.sqrt(num / den) if den > 0 else 0.0


def xatlas_figures(atlas, instances, t_gen, t_add, resolution, padding, layout_path, title):
    outs = xatlas_output(atlas, instances)
    w, h, pages = int(atlas.width), int(atlas.height), int(atlas.atlas_count)
    pos, uvt, uvr, page, iid = gather(outs, lambda o: o["uv1"], lambda o: o["page_per_tri"], w, h)
    f = compute_figures(pos, uvt, uvr, page, iid, w, h, pages, padding, layout_path, title)
    f.update({"status": "ok", "charts": int(atlas.chart_count), "pages": pages, "width": w, "height": h,
              "wall_seconds": t_gen, "generate_seconds": t_gen, "add_mesh_seconds": t_add,
              "texels_per_unit": float(atlas.texels_per_unit),
              "xatlas_utilization": [float(atlas.get_utilization(i)) for i in range(pages)]})
    return f


def _child_main(conn, fn, args):
    try:
        conn.send((True, fn(*args)))
    except Exception as exc:  # noqa: BLE001  (reported by the parent)
        conn.send((False, f"{type(exc).__name__}: {exc}"))
    finally:
        conn.close()


def in_child(fn, *args):
    """fn(*args) in a forked child process. A long run of xatlas calls in one process has crashed the
    bindings (a segmentation fault in a later case, never in that case alone): each case's xatlas work
    runs in its own child, and a crash there fails that case's xatlas figures, not the benchmark."""
    import multiprocessing
    ctx = multiprocessing.get_context("fork")
    recv, send = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_child_main, args=(send, fn, args))
    child.start()
    send.close()
    try:
        ok, value = recv.recv()
    except EOFError:
        child.join()
        raise RuntimeError(f"the xatlas child process died (exit code {child.exitcode})") from None
    child.join()
    if not ok:
        raise RuntimeError(value)
    return value


def run_xatlas(instances, resolution, padding, steps, tolerance, out_dir, name, repeats=1):
    """xatlas-default and xatlas-fit for one case. Returns {"xatlas-default": figures, "xatlas-fit": ...}."""
    res = {}
    os.makedirs(os.path.join(out_dir, "layouts"), exist_ok=True)
    lay = lambda tool: os.path.join(out_dir, "layouts", f"{name}-{tool}.png")  # noqa: E731

    atlas, t_gen, t_add = xatlas_generate(instances, resolution)
    for _ in range(repeats - 1):  # the least of `repeats` generate() times, as for kiln
        if t_gen > 5.0:
            break
        again, t_again, _ = xatlas_generate(instances, resolution)
        t_gen = min(t_gen, t_again)
        del again
    log(f"  xatlas-default: {t_gen:.2f} s, {atlas.width}x{atlas.height} x {atlas.atlas_count}, "
        f"{atlas.chart_count} charts, texels_per_unit {atlas.texels_per_unit:.4g}")
    res["xatlas-default"] = xatlas_figures(atlas, instances, t_gen, t_add, resolution, padding,
                                           lay("xatlas-default"), f"{name} xatlas-default")
    res["xatlas-default"]["options"] = {"resolution": resolution, "padding": 0, "texels_per_unit": 0.0}
    # Start from xatlas's own estimate scaled to fill R x R (the default run's page is only near R).
    t_start = (float(atlas.texels_per_unit) or 1.0) * math.sqrt(resolution ** 2 / max(1, atlas.width * atlas.height))
    del atlas

    # Fit one R x R page: bracket from t_start (x 1.25 up; / 1.25, or / sqrt(pages) when that is more,
    # down), then bisect geometrically until hi / lo < 1 + tolerance or `steps` runs are spent.
    search = []
    best = None  # (t, atlas, t_gen, t_add)
    lo = hi = None
    search_t0 = time.perf_counter()

    def attempt(t):
        atlas, t_gen, t_add = xatlas_generate(instances, resolution, padding, t)
        dens = xatlas_density(atlas, instances)
        fits = (atlas.atlas_count == 1 and atlas.width <= resolution and atlas.height <= resolution
                and dens >= 0.95 * t)
        search.append({"texels_per_unit": t, "fits": bool(fits), "pages": int(atlas.atlas_count),
                       "width": int(atlas.width), "height": int(atlas.height), "density": dens,
                       "generate_seconds": t_gen})
        log(f"  xatlas-fit t={t:.5g}: {'fits' if fits else 'no'} ({atlas.atlas_count} page(s) "
            f"{atlas.width}x{atlas.height}, density {dens:.4g}, {t_gen:.2f} s)")
        return fits, atlas, t_gen, t_add

    t = t_start
    for _ in range(steps):
        if lo is not None and hi is not None:
            if hi / lo < 1.0 + tolerance:
                break
            t = math.sqrt(lo * hi)
        fits, atlas, t_gen, t_add = attempt(t)
        if fits:
            if best is None or t > best[0]:
                best = (t, atlas, t_gen, t_add)
            lo = t
            if hi is None:
                t = t * 1.25
        else:
            hi = t
            pages = int(atlas.atlas_count)
            del atlas
            if lo is None:
                t = t / max(1.25, math.sqrt(pages))
    search_seconds = time.perf_counter() - search_t0
    if best is None:
        res["xatlas-fit"] = {"status": "failed", "error": f"no texels_per_unit in {steps} tries fits one "
                             f"{resolution}x{resolution} page", "search": search, "search_seconds": search_seconds}
        return res
    t, atlas, t_gen, t_add = best
    f = xatlas_figures(atlas, instances, t_gen, t_add, resolution, padding, lay("xatlas-fit"), f"{name} xatlas-fit")
    f.update({"search_seconds": search_seconds, "search_steps": len(search), "search": search,
              "bracket": [lo, hi], "options": {"resolution": resolution, "padding": padding,
                                               "texels_per_unit": t}})
    res["xatlas-fit"] = f
    return res


# ==================================================================================================
# kiln


def kiln_has_atlas(kiln):
    """(True, '') when `kiln --help` lists an `atlas` subcommand, else (False, why)."""
    if not kiln or not os.path.isfile(kiln) or not os.access(kiln, os.X_OK):
        return False, f"{kiln}: no such executable"
    try:
        p = subprocess.run([kiln, "--help"], capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.SubprocessError) as exc:
        return False, f"{kiln} --help failed: {exc}"
    text = p.stdout + p.stderr
    if re.search(r"^\s+atlas\b", text, re.M):
        return True, ""
    subs = re.findall(r"^\s{2}(\w+)\s{2,}", text.split("Subcommands:", 1)[-1], re.M)
    return False, f"{kiln} has no 'atlas' subcommand (it has: {', '.join(subs) or 'none'})"


def run_kiln(kiln, scene, name, packer, resolution, padding, out_dir, timeout, scene_instances, repeats=1):
    """run_kiln_once `repeats` times (the output is deterministic): the figures of the last run, with the
    least wall time and the least of each of the report's stage times."""
    best = None
    for _ in range(max(1, repeats)):
        r = run_kiln_once(kiln, scene, name, packer, resolution, padding, out_dir, timeout, scene_instances)
        if r.get("status") != "ok":
            return r
        if best is not None:
            r["wall_seconds"] = min(r["wall_seconds"], best["wall_seconds"])
            if isinstance(r.get("kiln_seconds"), dict) and isinstance(best.get("kiln_seconds"), dict):
                r["kiln_seconds"] = {k: min(v, best["kiln_seconds"].get(k, v)) if isinstance(v, (int, float)) else v
                                     for k, v in r["kiln_seconds"].items()}
        best = r
    best["repeats"] = max(1, repeats)
    return best


def run_kiln_once(kiln, scene, name, packer, resolution, padding, out_dir, timeout, scene_instances):
    glb = os.path.join(out_dir, f"{name}-{packer}.glb")
    report_path = os.path.join(out_dir, f"{name}-{packer}.json")
    for p in (glb, report_path):
        if os.path.exists(p):
            os.remove(p)
    cmd = [kiln, "atlas", scene, "-o", glb, "--resolution", str(resolution), "--padding", str(padding),
           *PACKERS[packer], "--report", report_path, "--quiet"]
    res = {"command": " ".join(cmd)}
    t0 = time.perf_counter()
    try:
        # Its own process group, so that a timeout ends everything it started.
        p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             start_new_session=True)
    except OSError as exc:
        res.update(status="failed", error=str(exc))
        return res
    try:
        _, stderr = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        try:
            os.killpg(p.pid, 9)
        except OSError:
            pass
        p.communicate()
        res.update(status="failed", error=f"timed out after {timeout} s")
        return res
    wall = time.perf_counter() - t0
    res["wall_seconds"] = wall
    res["exit_code"] = p.returncode
    if stderr.strip():
        res["stderr"] = stderr.strip().splitlines()[-20:]
    if p.returncode != 0:
        lines = stderr.strip().splitlines()
        res.update(status="failed", error=(lines[-1] if lines else f"exit code {p.returncode}"))
        return res
    try:
        report = None
        if os.path.exists(report_path):
            with open(report_path) as f:
                report = json.load(f)
            res["kiln_report"] = report
        insts, doc = load_instances(glb, want_uv1=True)
        atlas_info = ((doc.get("extras") or {}).get("kiln") or {}).get("atlas") or {}
        w = int(atlas_info.get("width") or (report or {}).get("width") or resolution)
        h = int(atlas_info.get("height") or (report or {}).get("height") or resolution)
        lm = [i for i in insts if i["lightmapped"]]
        with_uv = [i for i in lm if i["uv1"] is not None]
        pages_seen = max([i["page"] for i in with_uv], default=-1) + 1
        pages = int(atlas_info.get("pages") or (report or {}).get("pages") or pages_seen)
        pages = max(pages, pages_seen)
        pos, uvt, uvr, page, iid = gather(with_uv, lambda i: i["uv1"], lambda i: i["page"], w, h)
        f = compute_figures(pos, uvt, uvr, page, iid, w, h, pages, padding,
                            os.path.join(out_dir, "layouts", f"{name}-kiln-{packer}.png"), f"{name} kiln-{packer}")
        f.update({"status": "ok", "pages": pages, "width": w, "height": h, "wall_seconds": wall,
                  "charts": (report or {}).get("charts", f["uv_components"]),
                  "charts_source": "kiln report" if report and "charts" in report else "uv components",
                  "atlas_extras": atlas_info,
                  "lightmapped_instances_without_uv1": len(lm) - len(with_uv),
                  "input_lightmapped_triangles": int(sum(len(i["triangles"]) for i in scene_instances))})
        if report and isinstance(report.get("seconds"), dict):
            f["kiln_seconds"] = report["seconds"]
        res.update(f)
    except Exception as exc:  # a malformed output is a result too
        res.update(status="failed", error=f"reading {glb}: {type(exc).__name__}: {exc}")
    return res


# The xatlas side of the paired timing, in a child process of its own (many generate() calls in one
# process have crashed the bindings; a crash there then costs only this case's paired figures): it loads
# the scene once, then runs one xatlas-default generate() per line read and writes its seconds.
PAIRED_XATLAS_CHILD = """
import sys
sys.path.insert(0, sys.argv[1])
import bench_atlas as B
lm = [i for i in B.load_instances(sys.argv[2])[0] if i["lightmapped"]]
print("ready", flush=True)
for line in sys.stdin:
    atlas, seconds, _ = B.xatlas_generate(lm, int(sys.argv[3]))
    del atlas
    print(f"{seconds!r}", flush=True)
"""


def paired_timing(kiln, scene, resolution, padding, rounds, out_dir, name):
    """`rounds` rounds of xatlas-default generate() (in a child process) then one kiln horizon process (its
    build_atlas() time, `seconds.atlas`), alternating, so that both are measured at the same moments of the
    run (one round when xatlas takes over 5 s)."""
    report_path = os.path.join(out_dir, f"{name}-paired.json")
    glb = os.path.join(out_dir, f"{name}-paired.glb")
    cmd = [kiln, "atlas", scene, "-o", glb, "--resolution", str(resolution), "--padding", str(padding),
           *PACKERS["horizon"], "--report", report_path, "--quiet"]
    child = subprocess.Popen([sys.executable, "-c", PAIRED_XATLAS_CHILD, HERE, scene, str(resolution)],
                             stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    xs, ks = [], []
    try:
        if child.stdout.readline().strip() != "ready":
            return {"status": "failed", "error": "the xatlas child process did not start"}
        for _ in range(rounds):
            if xs and xs[0] > 5.0:  # one round where xatlas takes seconds (bunny: ~20 s), as for --repeats
                break
            child.stdin.write("run\n")
            child.stdin.flush()
            line = child.stdout.readline()
            if not line:
                return {"status": "failed", "error": f"the xatlas child process ended (exit code {child.wait()})"}
            xs.append(float(line))
            p = subprocess.run(cmd, capture_output=True, text=True)
            if p.returncode != 0:
                lines = p.stderr.strip().splitlines()
                return {"status": "failed", "error": lines[-1] if lines else f"exit code {p.returncode}"}
            with open(report_path) as f:
                ks.append(float(json.load(f)["seconds"]["atlas"]))
    finally:
        if child.poll() is None:
            child.stdin.close()
            child.wait()
        for path in (report_path, glb):
            if os.path.exists(path):
                os.remove(path)
    ratios = [k / x for k, x in zip(ks, xs) if x > 0]
    return {"status": "ok", "rounds": len(ks), "command": " ".join(cmd), "kiln_atlas_seconds": ks,
            "xatlas_generate_seconds": xs, "kiln_least": min(ks), "kiln_median": statistics.median(ks),
            "xatlas_least": min(xs), "xatlas_median": statistics.median(xs),
            "ratio_of_least": min(ks) / min(xs) if min(xs) > 0 else None,
            "median_ratio": statistics.median(ratios) if ratios else None}


# ==================================================================================================
# Output: table, charts


def fmt(v, spec):
    if v is None:
        return "–"
    return format(v, spec)


def kiln_atlas_seconds(r):
    """kiln's in-process atlas time (`seconds.atlas`; older reports: `seconds.total`), or None."""
    sec = r.get("kiln_seconds") or {}
    for key in ("atlas", "total"):
        if isinstance(sec.get(key), (int, float)):
            return float(sec[key])
    return None


def write_table(path, results, meta):
    lines = [f"# Atlas benchmark: {meta['resolution']}² pages, padding {meta['padding']} texels", ""]
    lines.append(f"{meta['date']}, {meta['machine']}, xatlas {meta['xatlas_version']}. {meta['kiln_note']}")
    lines.append("")
    lines.append("Time: kiln = wall clock of the whole `kiln atlas` process (start-up + load + atlas + write) "
                 "[kiln's `build_atlas()` alone, `seconds.atlas` from its report: the in-process time, as "
                 "xatlas's]; xatlas = `generate()` alone (fit: the run at the texels_per_unit found (the whole "
                 "search in parentheses)). The last column compares with xatlas-default's generate(): "
                 "kiln's process / kiln's build_atlas(). "
                 "Density in texels/m; util = UV area / page area; stretch normalized so an isometry is 1; "
                 "overlap and pad = texels (conservative footprints). xatlas-default has xatlas's padding 0 "
                 "and its own page size, so its pad column is not comparable.")
    lines.append("")
    lines.append("| case | tool | time s | charts | pages × size | texels/m | util % | L2 | L∞ | flipped | "
                 "overlap | pad | ≤ xatlas-default time (process / atlas) |")
    lines.append("|---|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---|")
    for name, case in results.items():
        tools = case.get("tools", {})
        xd = tools.get("xatlas-default", {})
        for tool in TOOLS:
            r = tools.get(tool)
            if r is None:
                continue
            if r.get("status") != "ok":
                lines.append(f"| {name} | {tool} | {fmt(r.get('wall_seconds'), '.3f')} | failed: "
                             f"{str(r.get('error', '')).replace('|', '/')[:120]} |||||||||")
                continue
            t = fmt(r["wall_seconds"], ".3f")
            if tool == "xatlas-fit" and "search_seconds" in r:
                t += f" ({r['search_seconds']:.1f})"
            atlas_s = kiln_atlas_seconds(r)
            if tool.startswith("kiln") and atlas_s is not None:
                t += f" [{atlas_s:.3f}]"
            target = ""
            if tool.startswith("kiln") and xd.get("status") == "ok":
                target = "yes" if r["wall_seconds"] <= xd["wall_seconds"] else "no"
                if atlas_s is not None:
                    target += " / " + ("yes" if atlas_s <= xd["wall_seconds"] else "no")
            lines.append(
                f"| {name} | {tool} | {t} | {r.get('charts')} | {r['pages']} × {r['width']}×{r['height']} | "
                f"{fmt(r['texel_density'], '.1f')} | {100 * r['utilization']:.1f} | {fmt(r['stretch_l2'], '.3f')} | "
                f"{fmt(r['stretch_linf'], '.2f')} | {r['flipped_triangles']} | {r['overlap_texels']} | "
                f"{r['padding_violation_texels']} | {target} |")
    lines.append("")
    paired = [(name, case["paired"]) for name, case in results.items()
              if (case.get("paired") or {}).get("status") == "ok"]
    if paired:
        lines.append("## Paired timing: kiln-horizon's build_atlas() against xatlas-default's generate()")
        lines.append("")
        lines.append("Each round runs xatlas-default's generate() and then one `kiln atlas --packer horizon` "
                     "process (its report's `seconds.atlas`), so both are timed at the same moments of the run; "
                     "the issue's target is a ratio ≤ 1.")
        lines.append("")
        lines.append("| case | rounds | kiln least / median s | xatlas least / median s | ratio of least | "
                     "median of ratios | ≤ 1 |")
        lines.append("|---|---:|---|---|---:|---:|---|")
        for name, pr in paired:
            lines.append(f"| {name} | {pr['rounds']} | {pr['kiln_least']:.3f} / {pr['kiln_median']:.3f} | "
                         f"{pr['xatlas_least']:.3f} / {pr['xatlas_median']:.3f} | {fmt(pr['ratio_of_least'], '.2f')} | "
                         f"{fmt(pr['median_ratio'], '.2f')} | "
                         f"{'yes' if (pr['median_ratio'] or 9) <= 1.0 else 'no'} |")
        lines.append("")
    with open(path, "w") as f:
        f.write("\n".join(lines))


def plot_utilization(path, results, meta):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    markers = {"kiln-kdtree": "s", "kiln-horizon": "D", "kiln-horizon-fast": "P", "xatlas-fit": "o",
               "xatlas-default": "^"}
    names = list(results)
    cmap = plt.get_cmap("tab20")
    fig, ax = plt.subplots(figsize=(10, 6.5))
    for ci, name in enumerate(names):
        for tool in TOOLS:
            r = results[name].get("tools", {}).get(tool)
            if not r or r.get("status") != "ok" or not r.get("wall_seconds"):
                continue
            y = r["utilization"]
            atlas_s = kiln_atlas_seconds(r) if tool.startswith("kiln") else None
            x = max(atlas_s if atlas_s is not None else r["wall_seconds"], 1e-4)
            if atlas_s is not None:  # the whole process, hollow, joined to the in-process point
                xp = max(r["wall_seconds"], 1e-4)
                ax.plot([x, xp], [y, y], color=cmap(ci % 20), linewidth=0.6, alpha=0.6, zorder=2)
                ax.scatter([xp], [y], marker=markers[tool], facecolors="none", edgecolors=cmap(ci % 20), s=22,
                           linewidths=0.7, zorder=2)
            ax.scatter([x], [y], marker=markers[tool], color=cmap(ci % 20), s=46, edgecolors="black",
                       linewidths=0.5, zorder=3)
            ax.annotate(name, (x, y), textcoords="offset points", xytext=(4, 3), fontsize=6)
    ax.set_xscale("log")
    ax.set_xlabel("time, s: kiln's build_atlas() and xatlas's generate(), in-process (filled); "
                  "kiln's whole process (hollow)")
    ax.set_ylabel("utilization (UV area / page area)")
    ax.set_title(f"Atlas: utilization vs time, {meta['resolution']}² pages, padding {meta['padding']}")
    ax.grid(True, which="both", alpha=0.3)
    from matplotlib.lines import Line2D
    h1 = [Line2D([], [], marker=m, linestyle="", color="grey", markeredgecolor="black", label=t)
          for t, m in markers.items()]
    h2 = [Line2D([], [], marker="o", linestyle="", color=cmap(i % 20), label=n) for i, n in enumerate(names)]
    leg = ax.legend(handles=h1, loc="upper left", fontsize=8, title="tool")
    ax.add_artist(leg)
    ax.legend(handles=h2, loc="lower right", fontsize=7, title="case", ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def plot_layouts(path, results, out_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = [n for n in results if any((results[n].get("tools", {}).get(t) or {}).get("layout_png") for t in TOOLS)]
    cols = [t for t in TOOLS if any((results[n].get("tools", {}).get(t) or {}).get("layout_png") for n in rows)]
    if not rows or not cols:
        return False
    fig, axes = plt.subplots(len(rows), len(cols), figsize=(2.6 * len(cols), 2.6 * len(rows)), squeeze=False)
    for i, n in enumerate(rows):
        for j, t in enumerate(cols):
            ax = axes[i][j]
            ax.set_xticks([])
            ax.set_yticks([])
            r = results[n].get("tools", {}).get(t) or {}
            p = os.path.join(out_dir, "layouts", r.get("layout_png", ""))
            if r.get("layout_png") and os.path.exists(p):
                ax.imshow(plt.imread(p), interpolation="nearest")
                ax.set_xlabel(f"{100 * r['utilization']:.0f}%  {r['width']}×{r['height']}"
                              + (f" ×{r['pages']}" if r['pages'] > 1 else ""), fontsize=7)
            else:
                ax.text(0.5, 0.5, "failed" if r.get("status") == "failed" else "–", ha="center", va="center",
                        transform=ax.transAxes, fontsize=9)
            if i == 0:
                ax.set_title(t, fontsize=9)
            if j == 0:
                ax.set_ylabel(n, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


# ==================================================================================================
# Driver


def file_digest(path):
    h = hashlib.sha1()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--kiln", default=DEFAULT_KILN)
    ap.add_argument("--resolution", type=int, default=1024)
    ap.add_argument("--padding", type=int, default=2)
    ap.add_argument("--out", default=DEFAULT_OUT)
    ap.add_argument("--cases", choices=("all", "real", "synthetic"), default="all")
    ap.add_argument("--only", help="run one case (" + ", ".join(list(REAL_CASES) + list(SYNTHETIC_CASES)) + ")")
    ap.add_argument("--scenes", default=os.path.join(REPO, "..", "shared", "scenes"),
                    help="folder of the real scenes (default ../shared/scenes from the repository root)")
    ap.add_argument("--no-cache", action="store_true", help="recompute xatlas even when cached")
    ap.add_argument("--no-kiln", action="store_true", help="benchmark xatlas only")
    ap.add_argument("--no-xatlas", action="store_true", help="benchmark kiln only (cached xatlas kept)")
    ap.add_argument("--xatlas-steps", type=int, default=12, help="generate() calls in the texels_per_unit search")
    ap.add_argument("--xatlas-tolerance", type=float, default=0.002,
                    help="stop the search when the bracket's ratio is below 1 + this")
    ap.add_argument("--timeout", type=float, default=1800, help="seconds before a kiln run counts as failed")
    ap.add_argument("--paired", type=int, default=7,
                    help="rounds of paired timing (xatlas-default, then kiln-horizon) on the issue's five "
                         "scenes; 0: none")
    ap.add_argument("--repeats", type=int, default=3,
                    help="runs of each kiln case and of xatlas-default (under 5 s); the least time is kept")
    args = ap.parse_args(argv)
    if args.resolution < 8 or args.padding < 0:
        ap.error("--resolution must be >= 8 and --padding >= 0")
    if args.repeats < 1:
        ap.error("--repeats must be >= 1")

    # Defaults are relative to the repository root; paths given on the command line, to the working directory.
    out_dir = os.path.join(REPO, DEFAULT_OUT) if args.out == DEFAULT_OUT else os.path.abspath(args.out)
    os.makedirs(os.path.join(out_dir, "layouts"), exist_ok=True)
    kiln = os.path.join(REPO, DEFAULT_KILN) if args.kiln == DEFAULT_KILN else os.path.abspath(args.kiln)
    scenes_dir = os.path.abspath(args.scenes)

    cases = []
    if args.cases in ("all", "real"):
        cases += [(n, "real") for n in REAL_CASES]
    if args.cases in ("all", "synthetic"):
        cases += [(n, "synthetic") for n in SYNTHETIC_CASES]
    if args.only:
        cases = [(n, k) for n, k in cases if n == args.only]
        if not cases:
            ap.error(f"--only {args.only}: no such case among --cases {args.cases}")

    if args.no_kiln:
        has_kiln, kiln_why = False, "kiln skipped (--no-kiln)"
    else:
        has_kiln, kiln_why = kiln_has_atlas(kiln)
    kiln_note = (f"kiln: {kiln}." if has_kiln else f"kiln not benchmarked: {kiln_why}; xatlas only.")
    if not has_kiln:
        log(f"note: {kiln_note}")

    try:
        import xatlas
        xatlas_version = getattr(xatlas, "__version__", "?")
    except ImportError as exc:
        if not args.no_xatlas:
            log(f"error: xatlas is not installed ({exc}); pip install -r bench/atlas/requirements.txt")
            return 1
        xatlas_version = "not installed"

    cache_path = os.path.join(out_dir, "xatlas_cache.json")
    cache = {}
    if os.path.exists(cache_path):
        try:
            with open(cache_path) as f:
                cache = json.load(f)
        except (OSError, ValueError):
            cache = {}

    meta = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "resolution": args.resolution,
            "padding": args.padding, "xatlas_version": xatlas_version, "numpy_version": np.__version__,
            "python": platform.python_version(),
            "machine": f"{platform.machine()} {os.cpu_count()} CPUs, {platform.system()} {platform.release()}",
            "kiln": kiln if has_kiln else None, "kiln_note": kiln_note,
            "xatlas_instances": "one add_mesh per lightmapped instance (node x primitive), world space",
            "bench_version": BENCH_VERSION}
    results = {}
    xatlas_seconds = 0.0
    for name, kind in cases:
        log(f"[{name}]")
        case = {"kind": kind, "target_set": name in TARGET_SET, "tools": {}}
        results[name] = case
        try:
            if kind == "real":
                scene = os.path.join(scenes_dir, REAL_CASES[name])
            else:
                scene = make_cases.make_case(name, os.path.join(out_dir, "cases"))
            case["scene"] = scene
            if not os.path.exists(scene):
                raise FileNotFoundError(f"{scene}: no such file")
            instances, _ = load_instances(scene)
        except Exception as exc:
            case["error"] = f"{type(exc).__name__}: {exc}"
            log(f"  skipped: {case['error']}")
            continue
        lm = [i for i in instances if i["lightmapped"]]
        case["instances"] = len(instances)
        case["lightmapped_instances"] = len(lm)
        case["triangles"] = int(sum(len(i["triangles"]) for i in lm))
        if any(i["scale"] != 1.0 for i in lm):
            case["warning"] = "extras.kiln.scale is set on some nodes; xatlas ignores it"

        # xatlas: from the cache when this case, page size, padding, scene content and search match.
        key = "|".join([name, str(args.resolution), str(args.padding), file_digest(scene),
                        f"xatlas {xatlas_version}", f"steps {args.xatlas_steps}",
                        f"tol {args.xatlas_tolerance}", f"v{BENCH_VERSION}"])
        cached = None if args.no_cache else cache.get(key)
        if cached is not None:
            log("  xatlas: cached (--no-cache recomputes)")
            for tool, v in json.loads(json.dumps(cached)).items():
                v["cached"] = True
                case["tools"][tool] = v
        elif not args.no_xatlas:
            load_before = os.getloadavg()[0]
            t0 = time.perf_counter()
            try:
                xr = in_child(run_xatlas, lm, args.resolution, args.padding, args.xatlas_steps,
                              args.xatlas_tolerance, out_dir, name, args.repeats)
            except Exception as exc:
                xr = {t: {"status": "failed", "error": f"{type(exc).__name__}: {exc}"}
                      for t in ("xatlas-fit", "xatlas-default")}
            dt = time.perf_counter() - t0
            xatlas_seconds += dt
            for v in xr.values():
                v.update(bench_seconds=dt, measured_at=datetime.datetime.now().isoformat(timespec="seconds"),
                         load_average_before=load_before)
            case["tools"].update(xr)
            if all(v.get("status") == "ok" for v in xr.values()):
                cache[key] = xr
                with open(cache_path + ".tmp", "w") as f:
                    json.dump(cache, f)
                os.replace(cache_path + ".tmp", cache_path)

        if has_kiln:
            for packer in PACKERS:
                r = run_kiln(kiln, scene, name, packer, args.resolution, args.padding, out_dir, args.timeout, lm,
                             args.repeats)
                case["tools"][f"kiln-{packer}"] = r
                if r.get("status") == "ok":
                    log(f"  kiln-{packer}: {r['wall_seconds']:.2f} s, utilization {100 * r['utilization']:.1f}%, "
                        f"{r['overlap_texels']} overlap texels")
                else:
                    log(f"  kiln-{packer}: failed: {r.get('error')}")
        if has_kiln and not args.no_xatlas and args.paired > 0 and name in TARGET_SET:
            try:
                pr = paired_timing(kiln, scene, args.resolution, args.padding, args.paired, out_dir, name)
            except Exception as exc:
                pr = {"status": "failed", "error": f"{type(exc).__name__}: {exc}"}
            case["paired"] = pr
            if pr.get("status") == "ok":
                log(f"  paired ({pr['rounds']} rounds): kiln {pr['kiln_least']:.3f} s, xatlas {pr['xatlas_least']:.3f} s "
                    f"(least); median of ratios {pr['median_ratio']:.2f}")
            else:
                log(f"  paired: failed: {pr.get('error')}")

    meta["xatlas_seconds_this_run"] = xatlas_seconds
    with open(os.path.join(out_dir, "results.json"), "w") as f:
        json.dump({"meta": meta, "cases": results}, f, indent=1)
    write_table(os.path.join(out_dir, "table.md"), results, meta)
    try:
        plot_utilization(os.path.join(out_dir, "utilization_vs_time.png"), results, meta)
        plot_layouts(os.path.join(out_dir, "atlas_cases.png"), results, out_dir)
    except Exception as exc:
        log(f"warning: charts not drawn: {type(exc).__name__}: {exc}")
    log(f"wrote {out_dir}/results.json, table.md, utilization_vs_time.png, atlas_cases.png "
        f"(xatlas: {xatlas_seconds:.1f} s this run)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
