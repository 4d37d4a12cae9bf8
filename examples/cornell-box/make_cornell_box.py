#!/usr/bin/env python3
"""Write examples/cornell-box/cornell-box.gltf: the classic Cornell box.

Why: kiln needs a small, well-known reference scene to bake and to compare
against published renders. The geometry is the measured data published by
Cornell University ("Cornell Box Data",
https://www.graphics.cornell.edu/online/box/data.html), given there in
millimetres and converted here to metres (x 0.001), Y up.

What is written: one self-contained glTF 2.0 file (the binary buffer is
embedded as a base64 data URI) with
  * mesh "room"        - three primitives: white (floor, ceiling, back wall),
                         red (left wall), green (right wall);
  * mesh "short_block", mesh "tall_block" - five quads each, white;
  * mesh "light"       - the emissive quad 0.1 mm below the ceiling,
                         KHR_materials_emissive_strength 17 so the emitted
                         radiance is (17, 12, 4);
  * a node per mesh under one identity root node "cornell_box", and a
    perspective camera node "camera" at the published camera position.
Every quad has its own 4 vertices (flat NORMAL = the unit face normal) and is
split into two triangles. Triangle winding is computed, not taken from the
listed order: room surfaces face into the room, the light faces down, block
faces face away from their block's centre (glTF front faces are CCW).

The script is deterministic: rerunning it rewrites byte-identical output.
Run: python3 examples/cornell-box/make_cornell_box.py
"""

import base64
import json
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "cornell-box.gltf")

MM_TO_M = 0.001

# Published data, millimetres. Vertex order as listed in the source; the
# winding is fixed up below.
FLOOR = [(552.8, 0, 0), (0, 0, 0), (0, 0, 559.2), (549.6, 0, 559.2)]
CEILING = [(556, 548.8, 0), (556, 548.8, 559.2), (0, 548.8, 559.2), (0, 548.8, 0)]
BACK = [(549.6, 0, 559.2), (0, 0, 559.2), (0, 548.8, 559.2), (556, 548.8, 559.2)]
RIGHT = [(0, 0, 559.2), (0, 0, 0), (0, 548.8, 0), (0, 548.8, 559.2)]       # green
LEFT = [(552.8, 0, 0), (549.6, 0, 559.2), (556, 548.8, 559.2), (556, 548.8, 0)]  # red
LIGHT = [(343, 548.7, 227), (343, 548.7, 332), (213, 548.7, 332), (213, 548.7, 227)]
SHORT_BLOCK = [
    [(130, 165, 65), (82, 165, 225), (240, 165, 272), (290, 165, 114)],
    [(290, 0, 114), (290, 165, 114), (240, 165, 272), (240, 0, 272)],
    [(130, 0, 65), (130, 165, 65), (290, 165, 114), (290, 0, 114)],
    [(82, 0, 225), (82, 165, 225), (130, 165, 65), (130, 0, 65)],
    [(240, 0, 272), (240, 165, 272), (82, 165, 225), (82, 0, 225)],
]
TALL_BLOCK = [
    [(423, 330, 247), (265, 330, 296), (314, 330, 456), (472, 330, 406)],
    [(423, 0, 247), (423, 330, 247), (472, 330, 406), (472, 0, 406)],
    [(472, 0, 406), (472, 330, 406), (314, 330, 456), (314, 0, 456)],
    [(314, 0, 456), (314, 330, 456), (265, 330, 296), (265, 0, 296)],
    [(265, 0, 296), (265, 330, 296), (423, 330, 247), (423, 0, 247)],
]
ROOM_CENTRE = (278.0, 274.0, 280.0)


def to_json(value, indent=0):
    """json.dumps with short containers kept on one line (readable diffs)."""
    flat = json.dumps(value)
    if len(flat) + indent <= 100 or not isinstance(value, (dict, list)) or not value:
        return flat
    pad, inner = " " * indent, " " * (indent + 1)
    if isinstance(value, dict):
        items = ["%s%s: %s" % (inner, json.dumps(k), to_json(v, indent + 1)) for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    items = [inner + to_json(v, indent + 1) for v in value]
    return "[\n" + ",\n".join(items) + "\n" + pad + "]"


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def normalize(a):
    length = math.sqrt(dot(a, a))
    return (a[0] / length, a[1] / length, a[2] / length)


def centroid(points):
    n = float(len(points))
    return tuple(sum(p[i] for p in points) / n for i in range(3))


def newell_normal(quad):
    """Unit normal of a (possibly very slightly non-planar) polygon, CCW."""
    nx = ny = nz = 0.0
    for i, p in enumerate(quad):
        q = quad[(i + 1) % len(quad)]
        nx += (p[1] - q[1]) * (p[2] + q[2])
        ny += (p[2] - q[2]) * (p[0] + q[0])
        nz += (p[0] - q[0]) * (p[1] + q[1])
    return normalize((nx, ny, nz))


def orient(quad, wanted):
    """Return the quad (vertex order possibly reversed) whose CCW normal points
    along `wanted` (a direction vector), plus that unit normal."""
    n = newell_normal(quad)
    if dot(n, wanted) < 0.0:
        quad = [quad[0], quad[3], quad[2], quad[1]]
        n = newell_normal(quad)
    assert dot(n, wanted) > 0.0
    # Both triangles (0,1,2) and (0,2,3) must agree with the chosen side.
    for tri in ((0, 1, 2), (0, 2, 3)):
        a, b, c = (quad[i] for i in tri)
        tn = normalize(cross(sub(b, a), sub(c, a)))
        assert dot(tn, wanted) > 0.0
        assert dot(tn, n) > 0.9999, "quad too far from planar"
    return quad, n


def room_quad(quad):
    return orient(quad, sub(ROOM_CENTRE, centroid(quad)))


def block_quads(quads):
    corners = []
    for q in quads:
        for p in q:
            if p not in corners:
                corners.append(p)
    assert len(corners) == 8
    centre = centroid(corners)
    return [orient(q, sub(centroid(q), centre)) for q in quads]


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


class Builder:
    def __init__(self):
        self.data = bytearray()
        self.buffer_views = []
        self.accessors = []

    def _view(self, blob, target):
        while len(self.data) % 4:
            self.data.append(0)
        self.buffer_views.append({
            "buffer": 0,
            "byteOffset": len(self.data),
            "byteLength": len(blob),
            "target": target,
        })
        self.data += blob
        return len(self.buffer_views) - 1

    def vec3(self, values, with_bounds):
        blob = b"".join(struct.pack("<3f", *v) for v in values)
        acc = {"bufferView": self._view(blob, 34962), "componentType": 5126,
               "count": len(values), "type": "VEC3"}
        if with_bounds:
            rounded = [[f32(c) for c in v] for v in values]
            acc["min"] = [min(v[i] for v in rounded) for i in range(3)]
            acc["max"] = [max(v[i] for v in rounded) for i in range(3)]
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def indices(self, values):
        blob = struct.pack("<%dH" % len(values), *values)
        self.accessors.append({"bufferView": self._view(blob, 34963), "componentType": 5123,
                               "count": len(values), "type": "SCALAR"})
        return len(self.accessors) - 1

    def primitive(self, oriented_quads, material):
        positions, normals, idx = [], [], []
        for quad, n in oriented_quads:
            base = len(positions)
            for p in quad:
                positions.append(tuple(c * MM_TO_M for c in p))
                normals.append(n)
            idx += [base, base + 1, base + 2, base, base + 2, base + 3]
        return {
            "attributes": {
                "POSITION": self.vec3(positions, True),
                "NORMAL": self.vec3(normals, False),
            },
            "indices": self.indices(idx),
            "material": material,
            "mode": 4,
        }


def material(name, rgb, emissive=None, strength=None):
    m = {
        "name": name,
        "pbrMetallicRoughness": {
            "baseColorFactor": [rgb[0], rgb[1], rgb[2], 1.0],
            "metallicFactor": 0.0,
            "roughnessFactor": 1.0,
        },
    }
    if emissive is not None:
        m["emissiveFactor"] = list(emissive)
        m["extensions"] = {"KHR_materials_emissive_strength": {"emissiveStrength": strength}}
    return m


def main():
    WHITE, RED, GREEN, LIGHT_MAT = 0, 1, 2, 3
    materials = [
        material("white", (0.725, 0.71, 0.68)),
        material("red", (0.63, 0.065, 0.05)),
        material("green", (0.14, 0.45, 0.091)),
        material("light", (0.78, 0.78, 0.78), (1.0, 0.70588, 0.23529), 17),
    ]

    b = Builder()
    light_quad = orient(LIGHT, (0.0, -1.0, 0.0))
    meshes = [
        {"name": "room", "primitives": [
            b.primitive([room_quad(FLOOR), room_quad(CEILING), room_quad(BACK)], WHITE),
            b.primitive([room_quad(LEFT)], RED),
            b.primitive([room_quad(RIGHT)], GREEN),
        ]},
        {"name": "short_block", "primitives": [b.primitive(block_quads(SHORT_BLOCK), WHITE)]},
        {"name": "tall_block", "primitives": [b.primitive(block_quads(TALL_BLOCK), WHITE)]},
        {"name": "light", "primitives": [b.primitive([light_quad], LIGHT_MAT)]},
    ]
    # Sanity checks on orientation of the room surfaces.
    assert room_quad(FLOOR)[1][1] > 0.99 and room_quad(CEILING)[1][1] < -0.99
    assert room_quad(BACK)[1][2] < -0.99
    assert room_quad(LEFT)[1][0] < -0.99 and room_quad(RIGHT)[1][0] > 0.99
    assert light_quad[1][1] < -0.99

    while len(b.data) % 4:
        b.data.append(0)

    yfov = 2.0 * math.atan(0.0125 / 0.035)
    doc = {
        "asset": {"version": "2.0", "generator": "kiln examples/cornell-box/make_cornell_box.py",
                  "copyright": "Geometry: Cornell University Program of Computer Graphics, "
                               "Cornell Box Data (https://www.graphics.cornell.edu/online/box/data.html)"},
        "extensionsUsed": ["KHR_materials_emissive_strength"],
        "scene": 0,
        "scenes": [{"name": "cornell_box", "nodes": [0]}],
        "nodes": [
            {"name": "cornell_box", "children": [1, 2, 3, 4, 5]},
            {"name": "room", "mesh": 0},
            {"name": "short_block", "mesh": 1},
            {"name": "tall_block", "mesh": 2},
            {"name": "light", "mesh": 3},
            {"name": "camera", "camera": 0,
             "translation": [0.278, 0.273, -0.8],
             "rotation": [0.0, 1.0, 0.0, 0.0]},
        ],
        "cameras": [{"name": "camera", "type": "perspective",
                     "perspective": {"yfov": yfov, "aspectRatio": 1.0,
                                     "znear": 0.01, "zfar": 100.0}}],
        "meshes": meshes,
        "materials": materials,
        "accessors": b.accessors,
        "bufferViews": b.buffer_views,
        "buffers": [{"byteLength": len(b.data),
                     "uri": "data:application/octet-stream;base64,"
                            + base64.b64encode(bytes(b.data)).decode("ascii")}],
    }
    text = to_json(doc) + "\n"
    with open(OUT, "w", encoding="utf-8", newline="\n") as f:
        f.write(text)
    print("wrote %s (%d bytes)" % (OUT, len(text)))


if __name__ == "__main__":
    main()
