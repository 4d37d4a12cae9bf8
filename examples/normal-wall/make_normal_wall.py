#!/usr/bin/env python3
"""Writes normal-wall.gltf, wall.bin and the two normal maps: two 2 m x 2 m walls side by side at z = 0,
facing +z, white, no lights of their own. The left one has a normal map that tilts every normal the same
way (tangent-space (0.4, 0.3, 1) normalised), the right one a grid of round bumps. The runtime's
directional test and golden image bake them under a sun (tests/cmake/runtime_bakes.cmake).

    python3 examples/normal-wall/make_normal_wall.py
"""
import base64
import json
import math
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


def png(path, w, h, rgb):
    """An 8-bit RGB PNG, rows top first."""
    raw = b"".join(b"\0" + bytes(rgb[y * w * 3:(y + 1) * w * 3]) for y in range(h))
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def encode(n):
    return [max(0, min(255, round((c * 0.5 + 0.5) * 255))) for c in n]


def tilted(size=4):
    l = math.sqrt(0.4 ** 2 + 0.3 ** 2 + 1)
    return encode((0.4 / l, 0.3 / l, 1 / l)) * (size * size)


def bumps(size=128, cells=4):
    out = []
    for y in range(size):
        for x in range(size):
            cx = (x + 0.5) / size * cells % 1 - 0.5
            cy = (y + 0.5) / size * cells % 1 - 0.5
            r2 = cx * cx + cy * cy
            if r2 < 0.16:  # a spherical cap of radius 0.4 cell; image up (+Y) is -v
                z = math.sqrt(0.16 - r2)
                n = (cx, -cy, z)
                l = math.sqrt(sum(c * c for c in n))
                out += encode([c / l for c in n])
            else:
                out += encode((0, 0, 1))
    return out


def main():
    png(os.path.join(HERE, "tilted_normal.png"), 4, 4, tilted())
    png(os.path.join(HERE, "bumps_normal.png"), 128, 128, bumps())
    # Two quads: x in [-2.1, -0.1] and [0.1, 2.1], y in [0, 2]; u along +x, v down (glTF).
    pos, nrm, uv, idx = [], [], [], []
    for k, x0 in enumerate((-2.1, 0.1)):
        base = 4 * k
        for (x, y, u, v) in ((x0, 0, 0, 1), (x0 + 2, 0, 1, 1), (x0 + 2, 2, 1, 0), (x0, 2, 0, 0)):
            pos += [x, y, 0.0]
            nrm += [0.0, 0.0, 1.0]
            uv += [u, v]
        idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    blob = struct.pack("<%df" % len(pos), *pos) + struct.pack("<%df" % len(nrm), *nrm) \
        + struct.pack("<%df" % len(uv), *uv) + struct.pack("<%dH" % len(idx), *idx)
    with open(os.path.join(HERE, "wall.bin"), "wb") as f:
        f.write(blob)
    n = len(pos) // 3
    half = n // 2
    views = [
        {"buffer": 0, "byteOffset": 0, "byteLength": 4 * len(pos)},
        {"buffer": 0, "byteOffset": 4 * len(pos), "byteLength": 4 * len(nrm)},
        {"buffer": 0, "byteOffset": 4 * (len(pos) + len(nrm)), "byteLength": 4 * len(uv)},
        {"buffer": 0, "byteOffset": 4 * (len(pos) + len(nrm) + len(uv)), "byteLength": 2 * len(idx)},
    ]
    accessors, meshes = [], []
    for k in range(2):
        a = len(accessors)
        lo = [-2.1 + 2.2 * k, 0, 0]
        accessors += [
            {"bufferView": 0, "byteOffset": 12 * half * k, "componentType": 5126, "count": half, "type": "VEC3",
             "min": lo, "max": [lo[0] + 2, 2, 0]},
            {"bufferView": 1, "byteOffset": 12 * half * k, "componentType": 5126, "count": half, "type": "VEC3"},
            {"bufferView": 2, "byteOffset": 8 * half * k, "componentType": 5126, "count": half, "type": "VEC2"},
            {"bufferView": 3, "byteOffset": 12 * k, "componentType": 5123, "count": 6, "type": "SCALAR"},
        ]
        meshes.append({"name": ("tilted", "bumps")[k], "primitives": [{
            "attributes": {"POSITION": a, "NORMAL": a + 1, "TEXCOORD_0": a + 2}, "indices": a + 3,
            "material": k}]})
    # The index accessors of the second quad count from its own first vertex.
    idx2 = [i - 4 if i >= 4 else i for i in idx]
    blob = blob[:4 * (len(pos) + len(nrm) + len(uv))] + struct.pack("<%dH" % len(idx2), *idx2)
    with open(os.path.join(HERE, "wall.bin"), "wb") as f:
        f.write(blob)
    doc = {
        "asset": {"version": "2.0", "generator": "examples/normal-wall/make_normal_wall.py"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"name": "tilted_wall", "mesh": 0}, {"name": "bumps_wall", "mesh": 1}],
        "meshes": meshes,
        "materials": [
            {"name": "white_" + name, "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1],
                                                             "metallicFactor": 0, "roughnessFactor": 1},
             "normalTexture": {"index": k}} for k, name in enumerate(("tilted", "bumps"))],
        "textures": [{"source": 0, "sampler": 0}, {"source": 1, "sampler": 0}],
        "samplers": [{"magFilter": 9729, "minFilter": 9729, "wrapS": 10497, "wrapT": 10497}],
        "images": [{"uri": "tilted_normal.png"}, {"uri": "bumps_normal.png"}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"uri": "wall.bin", "byteLength": len(blob)}],
    }
    with open(os.path.join(HERE, "normal-wall.gltf"), "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
