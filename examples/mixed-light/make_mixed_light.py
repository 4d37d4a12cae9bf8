#!/usr/bin/env python3
"""Writes mixed-light.gltf: a 4 m grey floor with a 1 m box on it, a point light "lamp" marked mixed
(extras.kiln.mixed: its direct light is left out of the lightmap for the runtime to add per pixel, through
the shadowmask) and a camera. One file: the buffer is a data URI. kiln's own, CC0. The runtime's tests
bake it with the lamp and a sun mixed, and the same scene with both baked in (tests/cmake/runtime_bakes.cmake).

    python3 examples/mixed-light/make_mixed_light.py
"""
import base64
import json
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def quad(corner, u, v):
    """Four corners and two triangles of a quad whose front face is cross(u, v)."""
    n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
    length = math.sqrt(sum(c * c for c in n))
    n = [c / length for c in n]
    pts = [corner, [corner[i] + u[i] for i in range(3)], [corner[i] + u[i] + v[i] for i in range(3)],
           [corner[i] + v[i] for i in range(3)]]
    return pts, [n] * 4


def mesh_blob(quads):
    pos, nrm, idx = [], [], []
    for corner, u, v in quads:
        pts, ns = quad(corner, u, v)
        base = len(pos)
        pos += pts
        nrm += ns
        idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    return pos, nrm, idx


def main():
    floor = [([-2, 0, -2], [0, 0, 4], [4, 0, 0])]
    lo, d = [-0.5, 0, -0.5], 1.0
    X, Y, Z = [d, 0, 0], [0, d, 0], [0, 0, d]
    add = lambda a, b: [a[i] + b[i] for i in range(3)]
    box = [(lo, Z, Y), (add(lo, X), Y, Z), (lo, X, Z), (add(lo, Y), Z, X), (lo, Y, X), (add(lo, Z), X, Y)]
    blob = b""
    views, accessors, meshes = [], [], []
    for name, quads in (("floor", floor), ("box", box)):
        pos, nrm, idx = mesh_blob(quads)
        flat_p = [c for p in pos for c in p]
        flat_n = [c for n in nrm for c in n]
        a = len(accessors)
        for data, fmt, kind in ((flat_p, "f", "VEC3"), (flat_n, "f", "VEC3"), (idx, "H", "SCALAR")):
            chunk = struct.pack("<%d%s" % (len(data), fmt), *data)
            chunk += b"\0" * (-len(chunk) % 4)
            views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(chunk)})
            acc = {"bufferView": len(views) - 1, "componentType": 5126 if fmt == "f" else 5123,
                   "count": len(data) // (3 if kind == "VEC3" else 1), "type": kind}
            if data is flat_p:
                acc["min"] = [min(p[i] for p in pos) for i in range(3)]
                acc["max"] = [max(p[i] for p in pos) for i in range(3)]
            accessors.append(acc)
            blob += chunk
        meshes.append({"name": name, "primitives": [{"attributes": {"POSITION": a, "NORMAL": a + 1},
                                                      "indices": a + 2, "material": 0}]})
    # The camera looks at the box from the lamp's far side, down at the floor and the shadows.
    eye, target = [2.6, 2.4, 3.4], [0.0, 0.3, 0.0]
    f = [target[i] - eye[i] for i in range(3)]
    yaw = math.atan2(-f[0], -f[2])
    pitch = math.atan2(f[1], math.hypot(f[0], f[2]))
    cy, sy, cp, sp = math.cos(yaw / 2), math.sin(yaw / 2), math.cos(pitch / 2), math.sin(pitch / 2)
    rotation = [cy * sp, sy * cp, -sy * sp, cy * cp]  # yaw about +y, then pitch about the local +x
    doc = {
        "asset": {"version": "2.0", "generator": "examples/mixed-light/make_mixed_light.py"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"name": "lamp", "type": "point", "color": [1.0, 0.9, 0.8], "intensity": 6.0,
             "extras": {"kiln": {"mixed": True}}}]}},
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2, 3]}],
        "nodes": [
            {"name": "floor", "mesh": 0},
            {"name": "box", "mesh": 1},
            {"name": "lamp", "translation": [1.4, 1.5, -1.3], "extensions": {"KHR_lights_punctual": {"light": 0}}},
            {"name": "camera", "camera": 0, "translation": eye, "rotation": rotation},
        ],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.87, "aspectRatio": 16 / 9, "znear": 0.05,
                                                               "zfar": 50}}],
        "meshes": meshes,
        "materials": [{"name": "grey", "pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.7, 0.7, 1],
                                                                 "metallicFactor": 0, "roughnessFactor": 1}}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode(),
                     "byteLength": len(blob)}],
    }
    with open(os.path.join(HERE, "mixed-light.gltf"), "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
