#!/usr/bin/env python3
"""Writes lit-room.gltf + lit-room.bin: a 4 x 2.5 x 4 m room (walls facing in) with a block on the floor,
an emissive ceiling panel, a point light, and two probe nodes (extras.kiln.probe, reflection_probe). The geometry lives in an external .bin, so the pipeline
example shows kiln_add_bake re-baking when a file the scene references changes.

    python3 make_lit_room.py   # in this folder; the outputs are committed
"""
import json
import struct

positions, normals, index_lists = [], [], []


def quad(corner, u, v, normal):
    """Two triangles over corner, corner+u, corner+u+v, corner+v (counter-clockwise seen from `normal`)."""
    base = len(positions)
    for p in (corner, [corner[i] + u[i] for i in range(3)], [corner[i] + u[i] + v[i] for i in range(3)],
              [corner[i] + v[i] for i in range(3)]):
        positions.append(p)
        normals.append(normal)
    return [base, base + 1, base + 2, base, base + 2, base + 3]


def box(lo, hi, inward):
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    X, Y, Z = [x1 - x0, 0, 0], [0, y1 - y0, 0], [0, 0, z1 - z0]
    faces = [([x0, y0, z0], Z, Y, [-1, 0, 0]), ([x1, y0, z0], Y, Z, [1, 0, 0]), ([x0, y0, z0], X, Z, [0, -1, 0]),
             ([x0, y1, z0], Z, X, [0, 1, 0]), ([x0, y0, z0], Y, X, [0, 0, -1]), ([x0, y0, z1], X, Y, [0, 0, 1])]
    out = []
    for corner, u, v, n in faces:
        if inward:
            out += quad(corner, v, u, [-c for c in n])
        else:
            out += quad(corner, u, v, n)
    return out


index_lists.append(box([-2, 0, -2], [2, 2.5, 2], inward=True))          # the room
index_lists.append(box([-0.6, 0, -0.4], [0.2, 0.9, 0.4], inward=False))  # a block
index_lists.append(quad([-0.5, 2.49, -0.5], [0, 0, 1], [1, 0, 0], [0, -1, 0]))  # ceiling panel, facing down

blob = b"".join(struct.pack("<3f", *p) for p in positions) + b"".join(struct.pack("<3f", *n) for n in normals)
index_offsets = []
for idx in index_lists:
    index_offsets.append(len(blob))
    blob += struct.pack("<%dH" % len(idx), *idx)
while len(blob) % 4:
    blob += b"\0"
n = len(positions)
views = [{"buffer": 0, "byteOffset": 0, "byteLength": 12 * n, "target": 34962},
         {"buffer": 0, "byteOffset": 12 * n, "byteLength": 12 * n, "target": 34962}]
accessors = [{"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3",
              "min": [min(p[i] for p in positions) for i in range(3)],
              "max": [max(p[i] for p in positions) for i in range(3)]},
             {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3"}]
for off, idx in zip(index_offsets, index_lists):
    views.append({"buffer": 0, "byteOffset": off, "byteLength": 2 * len(idx), "target": 34963})
    accessors.append({"bufferView": len(views) - 1, "componentType": 5123, "count": len(idx), "type": "SCALAR"})

materials = [
    {"name": "plaster", "pbrMetallicRoughness": {"baseColorFactor": [0.75, 0.72, 0.68, 1], "metallicFactor": 0}},
    {"name": "paint", "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.35, 0.7, 1], "metallicFactor": 0}},
    {"name": "panel", "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0},
     "emissiveFactor": [1, 0.95, 0.85], "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 6}}},
]
doc = {
    "asset": {"version": "2.0", "generator": "kiln examples/pipeline/make_lit_room.py"},
    "extensionsUsed": ["KHR_materials_emissive_strength", "KHR_lights_punctual"],
    "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 3, "color": [1, 0.9, 0.8]}]}},
    "scene": 0,
    "scenes": [{"nodes": [0, 1, 2, 3, 4, 5]}],
    "nodes": [{"name": "room", "mesh": 0}, {"name": "block", "mesh": 1}, {"name": "panel", "mesh": 2},
              {"name": "lamp", "translation": [1.2, 1.6, 1.0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
              # Probes placed by the artist: an irradiance probe and a reflection probe (extras.kiln).
              {"name": "probe_centre", "translation": [0.0, 1.4, 0.5], "extras": {"kiln": {"probe": True}}},
              {"name": "mirror_probe", "translation": [-1.2, 1.0, -1.2], "extras": {"kiln": {"reflection_probe": True}}}],
    "meshes": [{"name": name, "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2 + i,
                                               "material": mat}]}
               for i, (name, mat) in enumerate([("room", 0), ("block", 1), ("panel", 2)])],
    "materials": materials,
    "accessors": accessors,
    "bufferViews": views,
    "buffers": [{"uri": "lit-room.bin", "byteLength": len(blob)}],
}
with open("lit-room.bin", "wb") as f:
    f.write(blob)
with open("lit-room.gltf", "w") as f:
    json.dump(doc, f, indent=1)
    f.write("\n")
