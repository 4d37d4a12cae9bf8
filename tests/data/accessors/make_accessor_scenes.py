#!/usr/bin/env python3
"""Write tests/data/accessors/*: one piece of geometry encoded many legal ways.

Why: kiln's glTF loader must turn every legal glTF 2.0 encoding of vertex data
(component types, normalization, KHR_mesh_quantization, interleaving, sparse
accessors, strips and fans, node hierarchies given as TRS or as matrices,
mirroring transforms, external buffers, GLB, several buffers) into the same
world-space triangle list. Every file in the equal-geometry set below encodes
the SAME answer, written to expected.json, so a loader test can load each file
and compare with that one answer:

  two triangles making the unit square in the plane z = 0 (world space)
    triangle 0 = (0,0,0) (1,0,0) (1,1,0)
    triangle 1 = (0,0,0) (1,1,0) (0,1,0)
  NORMAL (0,0,1) at every vertex, TEXCOORD_0 = (x, 1 - y).

It also writes features.gltf (lights, materials, a texture, extras, a camera,
an animation and an unknown extension), which is not part of the equal-geometry
set; its expected values are in expected.json under "features".

After writing, the script decodes every file it produced with a small
reference decoder (below) and fails unless the result equals expected.json, so
the data files and the expected answer cannot drift apart.

Deterministic: rerunning rewrites byte-identical files.
Run: python3 tests/data/accessors/make_accessor_scenes.py
"""

import base64
import json
import math
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
GENERATOR = "kiln tests/data/accessors/make_accessor_scenes.py"

BYTE, UBYTE, SHORT, USHORT, UINT, FLOAT = 5120, 5121, 5122, 5123, 5125, 5126
CTYPE = {BYTE: ("b", 1), UBYTE: ("B", 1), SHORT: ("h", 2), USHORT: ("H", 2),
         UINT: ("I", 4), FLOAT: ("f", 4)}
NCOMP = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963

# The expected answer --------------------------------------------------------
A, B, C, D = (0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 1.0, 0.0), (0.0, 1.0, 0.0)
SQUARE = [A, B, C, D]                # vertex array used by most files
SQUARE_INDICES = [0, 1, 2, 0, 2, 3]
EXPECTED_TRIANGLES = [[A, B, C], [A, C, D]]
NORMAL = (0.0, 0.0, 1.0)


def uv_of(p):
    return (p[0], 1.0 - p[1])


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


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


# Small math helpers (4x4 matrices as row-major nested lists) ----------------
def mat_mul(a, b):
    return [[sum(a[r][k] * b[k][c] for k in range(4)) for c in range(4)] for r in range(4)]


def mat_identity():
    return [[1.0 if r == c else 0.0 for c in range(4)] for r in range(4)]


def mat_translate(t):
    m = mat_identity()
    for i in range(3):
        m[i][3] = float(t[i])
    return m


def mat_scale(s):
    m = mat_identity()
    for i in range(3):
        m[i][i] = float(s[i])
    return m


def mat_quat(q):
    x, y, z, w = q
    return [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w), 0.0],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w), 0.0],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y), 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]


def mat_rot_z_exact(quarter_turns):
    """Rotation about +Z by quarter_turns * 90 degrees, with exact entries."""
    c, s = [(1, 0), (0, 1), (-1, 0), (0, -1)][quarter_turns % 4]
    m = mat_identity()
    m[0][0], m[0][1], m[1][0], m[1][1] = float(c), float(-s), float(s), float(c)
    return m


def mat_column_major(m):
    return [m[r][c] for c in range(4) for r in range(4)]


def mat_from_column_major(v):
    return [[float(v[c * 4 + r]) for c in range(4)] for r in range(4)]


def det3(m):
    return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))


def normal_matrix(m):
    """Inverse transpose of the upper-left 3x3 (up to a positive factor: the
    cofactor matrix, sign-corrected by the determinant)."""
    cof = [[0.0] * 3 for _ in range(3)]
    for r in range(3):
        for c in range(3):
            rows = [i for i in range(3) if i != r]
            cols = [j for j in range(3) if j != c]
            minor = (m[rows[0]][cols[0]] * m[rows[1]][cols[1]]
                     - m[rows[0]][cols[1]] * m[rows[1]][cols[0]])
            cof[r][c] = minor * (-1 if (r + c) % 2 else 1)
    sign = 1.0 if det3(m) > 0 else -1.0
    return [[cof[r][c] * sign for c in range(3)] for r in range(3)]


def xform_point(m, p):
    return tuple(sum(m[r][k] * p[k] for k in range(3)) + m[r][3] for r in range(3))


def xform_normal(nm, n):
    v = [sum(nm[r][k] * n[k] for k in range(3)) for r in range(3)]
    length = math.sqrt(sum(c * c for c in v))
    return tuple(c / length for c in v)


def quat_axis_angle(axis, angle):
    s = math.sin(angle / 2.0)
    return [axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2.0)]


# Writer ---------------------------------------------------------------------
class Scene:
    """Collects buffers, bufferViews and accessors for one glTF document."""

    def __init__(self, nbuffers=1):
        self.buffers = [bytearray() for _ in range(nbuffers)]
        self.buffer_views = []
        self.accessors = []

    def view(self, blob, target=None, stride=None, buffer=0):
        data = self.buffers[buffer]
        while len(data) % 4:
            data.append(0)
        bv = {"buffer": buffer, "byteOffset": len(data), "byteLength": len(blob)}
        if stride is not None:
            assert stride % 4 == 0
            bv["byteStride"] = stride
        if target is not None:
            bv["target"] = target
        data += blob
        self.buffer_views.append(bv)
        return len(self.buffer_views) - 1

    def accessor(self, view, ctype, count, atype, byte_offset=0, normalized=False,
                 bounds=None, sparse=None):
        acc = {}
        if view is not None:
            acc["bufferView"] = view
            if byte_offset:
                acc["byteOffset"] = byte_offset
        acc["componentType"] = ctype
        if normalized:
            acc["normalized"] = True
        acc["count"] = count
        acc["type"] = atype
        if bounds is not None:
            acc["min"], acc["max"] = bounds
        if sparse is not None:
            acc["sparse"] = sparse
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def attribute(self, values, ctype=FLOAT, normalized=False, with_bounds=False,
                  buffer=0):
        """Tightly packed vertex attribute; elements padded to 4 bytes
        (glTF requires 4-byte aligned vertex attribute elements)."""
        ncomp = len(values[0])
        fmt, size = CTYPE[ctype]
        elem = ncomp * size
        stride = None if elem % 4 == 0 else (elem + 3) // 4 * 4
        pad = b"\0" * ((stride or elem) - elem)
        blob = b"".join(struct.pack("<%d%s" % (ncomp, fmt), *v) + pad for v in values)
        view = self.view(blob, ARRAY_BUFFER, stride, buffer)
        return self.accessor(view, ctype, len(values), "VEC%d" % ncomp,
                             normalized=normalized,
                             bounds=bounds_of(values, ctype) if with_bounds else None)

    def indices(self, values, ctype=UINT, buffer=0):
        fmt, _ = CTYPE[ctype]
        blob = struct.pack("<%d%s" % (len(values), fmt), *values)
        view = self.view(blob, ELEMENT_ARRAY_BUFFER, None, buffer)
        return self.accessor(view, ctype, len(values), "SCALAR")


def bounds_of(values, ctype):
    conv = f32 if ctype == FLOAT else int
    vals = [[conv(c) for c in v] for v in values]
    n = len(vals[0])
    if ctype == FLOAT:
        return ([min(v[i] for v in vals) + 0.0 for i in range(n)],
                [max(v[i] for v in vals) + 0.0 for i in range(n)])
    return ([min(v[i] for v in vals) for i in range(n)],
            [max(v[i] for v in vals) for i in range(n)])


def finish(scene, doc, fmt, name):
    """fmt: 'datauri' | 'external' | 'glb'. Returns {filename: bytes}."""
    files = {}
    buffers = []
    for i, data in enumerate(scene.buffers):
        while len(data) % 4:
            data.append(0)
        entry = {"byteLength": len(data)}
        if fmt == "datauri":
            entry["uri"] = ("data:application/octet-stream;base64,"
                            + base64.b64encode(bytes(data)).decode("ascii"))
        elif fmt == "external":
            bin_name = name.rsplit(".", 1)[0] + ".bin"
            entry["uri"] = bin_name
            files[bin_name] = bytes(data)
        elif fmt == "glb":
            assert i == 0
        buffers.append(entry)
    doc["accessors"] = scene.accessors
    doc["bufferViews"] = scene.buffer_views
    doc["buffers"] = buffers
    text = to_json(doc) + "\n"
    if fmt == "glb":
        files[name] = make_glb(text, bytes(scene.buffers[0]))
    else:
        files[name] = text.encode("utf-8")
    return files


def make_glb(json_text, bin_data):
    j = json_text.encode("utf-8")
    j += b" " * (-len(j) % 4)
    b = bin_data + b"\0" * (-len(bin_data) % 4)
    total = 12 + 8 + len(j) + 8 + len(b)
    return (struct.pack("<III", 0x46546C67, 2, total)
            + struct.pack("<II", len(j), 0x4E4F534A) + j
            + struct.pack("<II", len(b), 0x004E4942) + b)


def base_doc(extensions=None):
    doc = {"asset": {"version": "2.0", "generator": GENERATOR}}
    if extensions:
        doc["extensionsUsed"] = list(extensions)
        doc["extensionsRequired"] = list(extensions)
    doc["scene"] = 0
    doc["scenes"] = [{"nodes": [0]}]
    return doc


def simple(name, fmt="datauri", positions=None, pos_ctype=FLOAT, pos_norm=False,
           normals=None, nrm_ctype=FLOAT, nrm_norm=False,
           uvs=None, uv_ctype=FLOAT, uv_norm=False,
           indices=SQUARE_INDICES, idx_ctype=UINT, mode=4, node=None,
           extensions=None, nbuffers=1, index_buffer=0, world=None):
    """One mesh, one primitive, one node. Defaults are the plain baseline.
    `world`: the vertices' world positions when `positions` are stored in other
    units (quantized); the default UVs are computed from them."""
    positions = positions if positions is not None else SQUARE
    world = world if world is not None else positions
    normals = normals if normals is not None else [NORMAL] * len(positions)
    uvs = uvs if uvs is not None else [uv_of(p) for p in world]
    s = Scene(nbuffers)
    prim = {"attributes": {
        "POSITION": s.attribute(positions, pos_ctype, pos_norm, with_bounds=True),
        "NORMAL": s.attribute(normals, nrm_ctype, nrm_norm),
        "TEXCOORD_0": s.attribute(uvs, uv_ctype, uv_norm),
    }}
    if indices is not None:
        prim["indices"] = s.indices(indices, idx_ctype, index_buffer)
    prim["mode"] = mode
    doc = base_doc(extensions)
    doc["nodes"] = [dict({"name": "square", "mesh": 0}, **(node or {}))]
    doc["meshes"] = [{"name": "square", "primitives": [prim]}]
    return finish(s, doc, fmt, name)


# Individual files -----------------------------------------------------------
def interleaved(name):
    s = Scene()
    blob = b"".join(struct.pack("<3f3f2f", *(p + NORMAL + uv_of(p))) for p in SQUARE)
    view = s.view(blob, ARRAY_BUFFER, stride=32)
    prim = {"attributes": {
        "POSITION": s.accessor(view, FLOAT, 4, "VEC3", 0, bounds=bounds_of(SQUARE, FLOAT)),
        "NORMAL": s.accessor(view, FLOAT, 4, "VEC3", 12),
        "TEXCOORD_0": s.accessor(view, FLOAT, 4, "VEC2", 24),
    }, "indices": s.indices(SQUARE_INDICES), "mode": 4}
    doc = base_doc()
    doc["nodes"] = [{"name": "square", "mesh": 0}]
    doc["meshes"] = [{"name": "square", "primitives": [prim]}]
    return finish(s, doc, "datauri", name)


def sparse_scene(name, with_base_view):
    s = Scene()
    if with_base_view:
        wrong = [A, (7.0, 7.0, 7.0), C, (-5.0, -5.0, -5.0)]      # vertices 1 and 3 wrong
        base_view = s.view(b"".join(struct.pack("<3f", *p) for p in wrong), ARRAY_BUFFER)
        idx_ctype, sparse_idx = UBYTE, [1, 3]
    else:
        base_view = None
        idx_ctype, sparse_idx = USHORT, [0, 1, 2, 3]
    fmt, _ = CTYPE[idx_ctype]
    iv = s.view(struct.pack("<%d%s" % (len(sparse_idx), fmt), *sparse_idx))
    vv = s.view(b"".join(struct.pack("<3f", *SQUARE[i]) for i in sparse_idx))
    sparse = {"count": len(sparse_idx),
              "indices": {"bufferView": iv, "componentType": idx_ctype},
              "values": {"bufferView": vv}}
    prim = {"attributes": {
        "POSITION": s.accessor(base_view, FLOAT, 4, "VEC3",
                               bounds=bounds_of(SQUARE, FLOAT), sparse=sparse),
        "NORMAL": s.attribute([NORMAL] * 4),
        "TEXCOORD_0": s.attribute([uv_of(p) for p in SQUARE]),
    }, "indices": s.indices(SQUARE_INDICES), "mode": 4}
    doc = base_doc()
    doc["nodes"] = [{"name": "square", "mesh": 0}]
    doc["meshes"] = [{"name": "square", "primitives": [prim]}]
    return finish(s, doc, "datauri", name)


# Hierarchy: world = Parent * Child * local, local = 0.5 * p + (1, 1, 0).
LOCAL_SHIFT = (1.0, 1.0, 0.0)
PARENT_T, PARENT_S = (-2.0, -6.0, 0.0), (4.0, 1.0, 2.0)     # parent rotation: +90 deg about Z
CHILD_T, CHILD_S = (1.0, 0.0, 0.0), (2.0, 0.5, 1.0)         # child rotation: -90 deg about Z


def hierarchy_local_positions():
    return [tuple(0.5 * p[i] + LOCAL_SHIFT[i] for i in range(3)) for p in SQUARE]


def hierarchy(name, use_matrix):
    s = Scene()
    local = hierarchy_local_positions()
    prim = {"attributes": {
        "POSITION": s.attribute(local, with_bounds=True),
        "NORMAL": s.attribute([NORMAL] * 4),
        "TEXCOORD_0": s.attribute([uv_of(p) for p in SQUARE]),   # UVs follow the world square
    }, "indices": s.indices(SQUARE_INDICES), "mode": 4}
    if use_matrix:
        parent_m = mat_mul(mat_mul(mat_translate(PARENT_T), mat_rot_z_exact(1)), mat_scale(PARENT_S))
        child_m = mat_mul(mat_mul(mat_translate(CHILD_T), mat_rot_z_exact(-1)), mat_scale(CHILD_S))
        parent = {"name": "parent", "matrix": [v + 0.0 for v in mat_column_major(parent_m)]}
        child = {"name": "child", "mesh": 0, "matrix": [v + 0.0 for v in mat_column_major(child_m)]}
    else:
        parent = {"name": "parent",
                  "translation": list(PARENT_T),
                  "rotation": quat_axis_angle((0, 0, 1), math.pi / 2),
                  "scale": list(PARENT_S)}
        child = {"name": "child", "mesh": 0,
                 "translation": list(CHILD_T),
                 "rotation": quat_axis_angle((0, 0, 1), -math.pi / 2),
                 "scale": list(CHILD_S)}
    parent["children"] = [1]
    doc = base_doc()
    doc["nodes"] = [parent, child]
    doc["meshes"] = [{"name": "square_local", "primitives": [prim]}]
    return finish(s, doc, "datauri", name)


def multi_buffer(name):
    return simple(name, nbuffers=2, index_buffer=1)


# features.gltf ---------------------------------------------------------------
PNG_PIXELS = [[(255, 0, 0, 255), (0, 255, 0, 255)],
              [(0, 0, 255, 255), (188, 188, 188, 128)]]


def png_rgba8(rows):
    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    h, w = len(rows), len(rows[0])
    raw = b"".join(b"\0" + b"".join(bytes(px) for px in row) for row in rows)
    return (b"\x89PNG\r\n\x1a\n"
            + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 9))
            + chunk(b"IEND", b""))


SPOT_ROTATION = quat_axis_angle((1, 0, 0), -math.pi / 2)   # local -Z -> world -Y


def features(name):
    s = Scene()
    pos = s.attribute(SQUARE, with_bounds=True)
    nrm = s.attribute([NORMAL] * 4)
    uv = s.attribute([uv_of(p) for p in SQUARE])
    idx = s.indices(SQUARE_INDICES)

    def prim(material=None):
        p = {"attributes": {"POSITION": pos, "NORMAL": nrm, "TEXCOORD_0": uv}, "indices": idx}
        if material is not None:
            p["material"] = material
        p["mode"] = 4
        return p

    times = s.view(struct.pack("<2f", 0.0, 1.0))
    keys = s.view(struct.pack("<6f", 4.5, 0.0, 0.0, 4.5, 1.0, 0.0))
    t_acc = s.accessor(times, FLOAT, 2, "SCALAR", bounds=([0.0], [1.0]))
    k_acc = s.accessor(keys, FLOAT, 2, "VEC3")

    png = png_rgba8(PNG_PIXELS)
    unknown = {"EXT_kiln_test_unknown": {"hello": "world"}}
    doc = {
        "asset": {"version": "2.0", "generator": GENERATOR},
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_emissive_strength",
                           "EXT_kiln_test_unknown"],
        "extensions": {
            "KHR_lights_punctual": {"lights": [
                {"name": "point", "type": "point", "color": [1.0, 0.5, 0.25],
                 "intensity": 10.0, "range": 5.0},
                {"name": "spot", "type": "spot", "intensity": 20.0,
                 "spot": {"innerConeAngle": 0.3, "outerConeAngle": 0.6}},
                {"name": "sun", "type": "directional", "intensity": 3.0},
            ]},
            "EXT_kiln_test_unknown": {"hello": "world"},
        },
        "scene": 0,
        "scenes": [{"name": "features", "nodes": list(range(10))}],
        "nodes": [
            {"name": "emissive", "mesh": 0, "translation": [-3.0, 0.0, 0.0]},
            {"name": "mask", "mesh": 1, "translation": [-1.5, 0.0, 0.0]},
            {"name": "textured", "mesh": 2},
            {"name": "metal", "mesh": 3, "translation": [1.5, 0.0, 0.0]},
            {"name": "excluded", "mesh": 4, "translation": [3.0, 0.0, 0.0],
             "extras": {"kiln": {"lightmap": False}}},
            {"name": "scaled", "mesh": 5, "translation": [4.5, 0.0, 0.0],
             "extras": {"kiln": {"scale": 2.0}}},
            {"name": "point_light", "translation": [0.0, 2.0, 0.0],
             "extensions": {"KHR_lights_punctual": {"light": 0}}},
            {"name": "spot_light", "translation": [1.0, 3.0, 0.0], "rotation": SPOT_ROTATION,
             "extensions": {"KHR_lights_punctual": {"light": 1}}},
            {"name": "sun", "translation": [0.0, 5.0, 0.0],
             "extensions": {"KHR_lights_punctual": {"light": 2}}},
            {"name": "camera", "camera": 0, "translation": [0.0, 1.0, 6.0]},
        ],
        "cameras": [{"name": "camera", "type": "perspective",
                     "perspective": {"yfov": 0.8, "aspectRatio": 1.5, "znear": 0.1, "zfar": 100.0}}],
        "meshes": [
            {"name": "emissive_quad", "primitives": [prim(0)]},
            {"name": "mask_quad", "primitives": [prim(1)]},
            {"name": "textured_quad", "primitives": [prim(2)]},
            {"name": "metal_quad", "primitives": [prim(3)]},
            {"name": "excluded_quad", "primitives": [prim()]},
            {"name": "scaled_quad", "primitives": [prim()]},
        ],
        "materials": [
            {"name": "emissive", "pbrMetallicRoughness": {"metallicFactor": 0.0},
             "emissiveFactor": [1.0, 1.0, 1.0],
             "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 5.0}}},
            {"name": "mask", "pbrMetallicRoughness": {"metallicFactor": 0.0},
             "alphaMode": "MASK", "alphaCutoff": 0.3},
            {"name": "textured", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0},
                                                          "metallicFactor": 0.0}},
            {"name": "metal", "pbrMetallicRoughness": {"metallicFactor": 1.0},
             "extensions": unknown},
        ],
        "textures": [{"sampler": 0, "source": 0}],
        "samplers": [{"magFilter": 9728, "minFilter": 9728, "wrapS": 33071, "wrapT": 33071}],
        "images": [{"name": "rgba_2x2",
                    "uri": "data:image/png;base64," + base64.b64encode(png).decode("ascii")}],
        "animations": [{"name": "move_scaled",
                        "samplers": [{"input": t_acc, "output": k_acc, "interpolation": "LINEAR"}],
                        "channels": [{"sampler": 0, "target": {"node": 5, "path": "translation"}}]}],
    }
    return finish(s, doc, "datauri", name)


FEATURES_EXPECTED = {
    "file": "features.gltf",
    "note": "Not part of the equal-geometry set. Every mesh is the unit quad of the "
            "main set moved by its node's translation. Light directions are the node's "
            "local -Z in world space.",
    "lights": [
        {"node": "point_light", "type": "point", "position": [0, 2, 0],
         "color": [1, 0.5, 0.25], "intensity": 10, "range": 5},
        {"node": "spot_light", "type": "spot", "position": [1, 3, 0], "direction": [0, -1, 0],
         "color": [1, 1, 1], "intensity": 20, "range": None,
         "innerConeAngle": 0.3, "outerConeAngle": 0.6},
        {"node": "sun", "type": "directional", "direction": [0, 0, -1],
         "color": [1, 1, 1], "intensity": 3},
    ],
    "materials": {
        "emissive": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0, "roughnessFactor": 1,
                     "emissiveFactor": [1, 1, 1], "emissiveStrength": 5,
                     "emitted_radiance": [5, 5, 5], "alphaMode": "OPAQUE"},
        "mask": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0, "roughnessFactor": 1,
                 "alphaMode": "MASK", "alphaCutoff": 0.3},
        "textured": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0, "roughnessFactor": 1,
                     "baseColorTexture": {"width": 2, "height": 2, "format": "RGBA8",
                                          "pixels_row_major_top_left_first": [
                                              list(px) for row in PNG_PIXELS for px in row],
                                          "sampler": "NEAREST, CLAMP_TO_EDGE"},
                     "alphaMode": "OPAQUE"},
        "metal": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 1, "roughnessFactor": 1,
                  "alphaMode": "OPAQUE", "extensions": {"EXT_kiln_test_unknown": {"hello": "world"}}},
    },
    "unmaterialed_meshes": ["excluded_quad", "scaled_quad"],
    "nodes": {
        "excluded": {"translation": [3, 0, 0], "extras": {"kiln": {"lightmap": False}}},
        "scaled": {"translation": [4.5, 0, 0], "extras": {"kiln": {"scale": 2.0}}},
    },
    "camera": {"node": "camera", "type": "perspective", "position": [0, 1, 6],
               "direction": [0, 0, -1], "yfov": 0.8, "aspectRatio": 1.5, "znear": 0.1, "zfar": 100},
    "animation": {"name": "move_scaled", "node": "scaled", "path": "translation",
                  "interpolation": "LINEAR", "times": [0, 1],
                  "values": [[4.5, 0, 0], [4.5, 1, 0]],
                  "note": "a static baker should use the node's rest translation [4.5, 0, 0]"},
    "unknown_extension": {"name": "EXT_kiln_test_unknown", "on": ["root", "material metal"],
                          "in_extensionsUsed": True, "in_extensionsRequired": False,
                          "expected": "load; ignore (a warning at most)"},
}


# The file table -------------------------------------------------------------
QUANT = ["KHR_mesh_quantization"]
FILES = [
    ("float_uint32.gltf", "plain baseline: FLOAT attributes, UNSIGNED_INT indices",
     lambda n: simple(n)),
    ("indices_ubyte.gltf", "indices UNSIGNED_BYTE", lambda n: simple(n, idx_ctype=UBYTE)),
    ("indices_ushort.gltf", "indices UNSIGNED_SHORT", lambda n: simple(n, idx_ctype=USHORT)),
    ("no_indices.gltf", "non-indexed triangle list, 6 vertices",
     lambda n: simple(n, positions=[A, B, C, A, C, D], indices=None)),
    ("texcoord_ubyte_norm.gltf", "TEXCOORD_0 UNSIGNED_BYTE normalized (255 -> 1.0), byteStride 4",
     lambda n: simple(n, uvs=[tuple(int(c * 255) for c in uv_of(p)) for p in SQUARE],
                      uv_ctype=UBYTE, uv_norm=True)),
    ("texcoord_ushort_norm.gltf", "TEXCOORD_0 UNSIGNED_SHORT normalized (65535 -> 1.0)",
     lambda n: simple(n, uvs=[tuple(int(c * 65535) for c in uv_of(p)) for p in SQUARE],
                      uv_ctype=USHORT, uv_norm=True)),
    ("quantized_position_short.gltf",
     "KHR_mesh_quantization: POSITION SHORT not normalized (0..1024, byteStride 8), "
     "node scale 1/1024 = 0.0009765625",
     lambda n: simple(n, positions=[tuple(int(c * 1024) for c in p) for p in SQUARE],
                      pos_ctype=SHORT, node={"scale": [1 / 1024.0] * 3}, extensions=QUANT,
                      world=SQUARE)),
    ("quantized_position_byte_norm.gltf",
     "KHR_mesh_quantization: POSITION BYTE normalized (127 -> 1.0), byteStride 4",
     lambda n: simple(n, positions=[tuple(int(c * 127) for c in p) for p in SQUARE],
                      pos_ctype=BYTE, pos_norm=True, extensions=QUANT, world=SQUARE)),
    ("normal_byte_norm.gltf", "KHR_mesh_quantization: NORMAL BYTE normalized (0,0,127), byteStride 4",
     lambda n: simple(n, normals=[(0, 0, 127)] * 4, nrm_ctype=BYTE, nrm_norm=True,
                      extensions=QUANT)),
    ("normal_short_norm.gltf",
     "KHR_mesh_quantization: NORMAL SHORT normalized (0,0,32767), byteStride 8",
     lambda n: simple(n, normals=[(0, 0, 32767)] * 4, nrm_ctype=SHORT, nrm_norm=True,
                      extensions=QUANT)),
    ("texcoord_short_norm.gltf", "KHR_mesh_quantization: TEXCOORD_0 SHORT normalized (32767 -> 1.0)",
     lambda n: simple(n, uvs=[tuple(int(c * 32767) for c in uv_of(p)) for p in SQUARE],
                      uv_ctype=SHORT, uv_norm=True, extensions=QUANT)),
    ("interleaved_stride.gltf",
     "POSITION+NORMAL+TEXCOORD_0 interleaved in one bufferView, byteStride 32, "
     "accessor byteOffsets 0/12/24", interleaved),
    ("sparse_positions.gltf",
     "POSITION bufferView has wrong values for vertices 1 and 3; accessor.sparse "
     "(indices UNSIGNED_BYTE [1,3], FLOAT values) corrects them",
     lambda n: sparse_scene(n, True)),
    ("sparse_no_bufferview.gltf",
     "POSITION accessor without bufferView: all 4 values from accessor.sparse "
     "(indices UNSIGNED_SHORT [0,1,2,3])",
     lambda n: sparse_scene(n, False)),
    ("strip.gltf",
     "mode 5 TRIANGLE_STRIP, indices [1,2,0,3] into (A,B,C,D); see file_notes",
     lambda n: simple(n, indices=[1, 2, 0, 3], mode=5)),
    ("fan.gltf", "mode 6 TRIANGLE_FAN, non-indexed, vertices A,B,C,D (exact order)",
     lambda n: simple(n, indices=None, mode=6)),
    ("hierarchy_trs.gltf",
     "local square scaled 0.5 and shifted by (1,1,0); parent node T(-2,-6,0) R(+90 deg Z) "
     "S(4,1,2), child node T(1,0,0) R(-90 deg Z) S(2,0.5,1) (quaternions)",
     lambda n: hierarchy(n, False)),
    ("hierarchy_matrix.gltf", "same as hierarchy_trs.gltf with node.matrix (column-major)",
     lambda n: hierarchy(n, True)),
    ("mirrored.gltf",
     "node scale (-1,1,1), local positions mirrored (x -> -x), index order stored as "
     "[0,2,1, 0,3,2] so that flipping winding for det < 0 gives the expected order",
     lambda n: simple(n, positions=[(0.0 - p[0], p[1], p[2]) for p in SQUARE],
                      uvs=[uv_of(p) for p in SQUARE], indices=[0, 2, 1, 0, 3, 2],
                      node={"scale": [-1.0, 1.0, 1.0]})),
    ("external_buffer.gltf", "buffer in external_buffer.bin, by relative uri",
     lambda n: simple(n, fmt="external")),
    ("binary.glb", "GLB container (JSON chunk + BIN chunk)", lambda n: simple(n, fmt="glb")),
    ("multi_buffer.gltf", "attributes in buffer 0, indices in buffer 1 (both data URIs)",
     multi_buffer),
]

ORDER_NOTES = {
    "strip.gltf": {
        "order": "any",
        "order_note": "Triangle order is as expected but a 4-vertex strip cannot reproduce "
                      "the exact first-vertex of both triangles, so each triangle is a cyclic "
                      "rotation (same winding) of the expected one.",
        "triangles_exact": {
            "if_odd_triangle_is_(i+1,i,i+2)": [[B, C, A], [A, C, D]],
            "if_odd_triangle_is_(i,i+2,i+1)_as_in_gltf_spec": [[B, C, A], [C, D, A]],
        },
    },
    "mirrored.gltf": {
        "order": "exact",
        "winding_flip": "(i0,i1,i2) -> (i0,i2,i1)",
        "order_note": "Exact when the loader flips det<0 winding by swapping the 2nd and 3rd "
                      "vertex; a loader that reverses all three gets cyclic rotations.",
    },
    "hierarchy_trs.gltf": {"tolerance": 1e-5,
                           "order_note": "quaternion rotation: compare positions with a tolerance"},
}


# Reference decoder (self-check) ----------------------------------------------
def load(path):
    raw = open(path, "rb").read()
    glb_bin = None
    if path.endswith(".glb"):
        magic, version, length = struct.unpack_from("<III", raw, 0)
        assert magic == 0x46546C67 and version == 2 and length == len(raw)
        off, chunks = 12, []
        while off < length:
            clen, ctype = struct.unpack_from("<II", raw, off)
            assert clen % 4 == 0
            chunks.append((ctype, raw[off + 8:off + 8 + clen]))
            off += 8 + clen
        assert chunks[0][0] == 0x4E4F534A and chunks[1][0] == 0x004E4942
        doc = json.loads(chunks[0][1].decode("utf-8"))
        glb_bin = chunks[1][1]
    else:
        doc = json.loads(raw.decode("utf-8"))
    assert doc["asset"]["version"] == "2.0"
    buffers = []
    for b in doc["buffers"]:
        uri = b.get("uri")
        if uri is None:
            data = glb_bin
        elif uri.startswith("data:"):
            data = base64.b64decode(uri.split(",", 1)[1])
        else:
            data = open(os.path.join(os.path.dirname(path), uri), "rb").read()
        assert b["byteLength"] <= len(data)
        buffers.append(data[:b["byteLength"]])
    for bv in doc["bufferViews"]:
        assert bv.get("byteOffset", 0) + bv["byteLength"] <= len(buffers[bv["buffer"]])
        assert bv.get("byteStride", 4) % 4 == 0

    def read_raw(view_index, offset, ctype, ncomp, count, is_vertex_attr):
        fmt, size = CTYPE[ctype]
        bv = doc["bufferViews"][view_index]
        elem = size * ncomp
        stride = bv.get("byteStride", elem)
        start = bv.get("byteOffset", 0) + offset
        assert offset % size == 0 and start % size == 0
        if is_vertex_attr:
            assert offset % 4 == 0 and stride % 4 == 0
        assert count == 0 or offset + stride * (count - 1) + elem <= bv["byteLength"]
        data = buffers[bv["buffer"]]
        return [struct.unpack_from("<%d%s" % (ncomp, fmt), data, start + k * stride)
                for k in range(count)]

    def read(acc_index, is_vertex_attr=False):
        acc = doc["accessors"][acc_index]
        ctype, ncomp, count = acc["componentType"], NCOMP[acc["type"]], acc["count"]
        if "bufferView" in acc:
            vals = [list(v) for v in read_raw(acc["bufferView"], acc.get("byteOffset", 0),
                                              ctype, ncomp, count, is_vertex_attr)]
        else:
            vals = [[0] * ncomp for _ in range(count)]
        sp = acc.get("sparse")
        if sp:
            idx = [v[0] for v in read_raw(sp["indices"]["bufferView"],
                                          sp["indices"].get("byteOffset", 0),
                                          sp["indices"]["componentType"], 1, sp["count"], False)]
            assert idx == sorted(set(idx))
            new = read_raw(sp["values"]["bufferView"], sp["values"].get("byteOffset", 0),
                           ctype, ncomp, sp["count"], False)
            for i, v in zip(idx, new):
                vals[i] = list(v)
        if "min" in acc:   # bounds are in stored (pre-normalization) units
            for i in range(ncomp):
                assert min(v[i] for v in vals) == acc["min"][i], (path, acc_index)
                assert max(v[i] for v in vals) == acc["max"][i], (path, acc_index)
        if acc.get("normalized"):
            maxv = {BYTE: 127.0, UBYTE: 255.0, SHORT: 32767.0, USHORT: 65535.0}[ctype]
            vals = [[max(c / maxv, -1.0) for c in v] for v in vals]
        return [tuple(float(c) for c in v) for v in vals]

    def local_matrix(node):
        if "matrix" in node:
            return mat_from_column_major(node["matrix"])
        m = mat_translate(node.get("translation", [0, 0, 0]))
        m = mat_mul(m, mat_quat(node.get("rotation", [0, 0, 0, 1])))
        return mat_mul(m, mat_scale(node.get("scale", [1, 1, 1])))

    triangles, node_world = [], {}

    def visit(ni, parent, depth):
        assert depth < 64
        node = doc["nodes"][ni]
        world = mat_mul(parent, local_matrix(node))
        node_world[node.get("name", ni)] = world
        if "mesh" in node:
            for prim in doc["meshes"][node["mesh"]]["primitives"]:
                attrs = prim["attributes"]
                pos = read(attrs["POSITION"], True)
                nrm = read(attrs["NORMAL"], True)
                uvs = read(attrs["TEXCOORD_0"], True)
                if "indices" in prim:
                    idx = [int(v[0]) for v in read(prim["indices"])]
                else:
                    idx = list(range(len(pos)))
                mode = prim.get("mode", 4)
                if mode == 4:
                    tris = [tuple(idx[i:i + 3]) for i in range(0, len(idx), 3)]
                elif mode == 5:
                    tris = [(idx[i], idx[i + 1], idx[i + 2]) if i % 2 == 0
                            else (idx[i + 1], idx[i], idx[i + 2]) for i in range(len(idx) - 2)]
                elif mode == 6:
                    tris = [(idx[0], idx[i + 1], idx[i + 2]) for i in range(len(idx) - 2)]
                else:
                    raise AssertionError("mode")
                if det3(world) < 0:
                    tris = [(a, c, b) for a, b, c in tris]
                nm = normal_matrix(world)
                for t in tris:
                    triangles.append([(xform_point(world, pos[i]), xform_normal(nm, nrm[i]), uvs[i])
                                      for i in t])
        for ci in node.get("children", []):
            visit(ci, world, depth + 1)

    for ni in doc["scenes"][doc.get("scene", 0)]["nodes"]:
        visit(ni, mat_identity(), 0)
    used = set(doc.get("extensionsUsed", []))
    assert set(doc.get("extensionsRequired", [])) <= used
    return doc, triangles, node_world


def close(a, b, tol):
    return all(abs(x - y) <= tol for x, y in zip(a, b))


def check_geometry(path, notes):
    _, tris, _ = load(path)
    tol = notes.get("tolerance", 0.0)
    assert len(tris) == len(EXPECTED_TRIANGLES), path
    for got, want in zip(tris, EXPECTED_TRIANGLES):
        got_pos = [v[0] for v in got]
        if notes.get("order") == "any":
            rotations = [got_pos[k:] + got_pos[:k] for k in range(3)]
            assert any(all(close(g, w, tol) for g, w in zip(r, want)) for r in rotations), path
        else:
            assert all(close(g, w, tol) for g, w in zip(got_pos, want)), (path, got_pos, want)
        for p, n, uv in got:
            assert close(n, NORMAL, 1e-12), (path, n)
            assert close(uv, uv_of(p), max(tol, 0.0)), (path, uv, p)
        # front face must be CCW seen from +z
        (ax, ay, _), (bx, by, _), (cx, cy, _) = got_pos
        assert (bx - ax) * (cy - ay) - (by - ay) * (cx - ax) > 0, path


def check_features(path):
    doc, tris, worlds = load(path)
    assert len(tris) == 12
    lights = doc["extensions"]["KHR_lights_punctual"]["lights"]
    for want in FEATURES_EXPECTED["lights"]:
        w = worlds[want["node"]]
        node = next(n for n in doc["nodes"] if n["name"] == want["node"])
        light = lights[node["extensions"]["KHR_lights_punctual"]["light"]]
        assert light["type"] == want["type"]
        assert close(light.get("color", [1, 1, 1]), want["color"], 0)
        assert light["intensity"] == want["intensity"]
        assert light.get("range") == want.get("range")
        if "position" in want:
            assert close(xform_point(w, (0, 0, 0)), want["position"], 1e-12)
        if "direction" in want:
            d = [w[r][0] * 0 + w[r][1] * 0 + w[r][2] * -1.0 for r in range(3)]
            assert close(d, want["direction"], 1e-12), d
    png = base64.b64decode(doc["images"][0]["uri"].split(",", 1)[1])
    assert png.startswith(b"\x89PNG\r\n\x1a\n")
    idat = png[8 + 25:]
    (ilen,) = struct.unpack(">I", idat[:4])
    raw = zlib.decompress(idat[8:8 + ilen])
    assert raw == b"".join(b"\0" + b"".join(bytes(p) for p in row) for row in PNG_PIXELS)


def main():
    outputs = {}
    descriptions = {}
    for name, desc, fn in FILES:
        descriptions[name] = desc
        for fname, data in fn(name).items():
            assert fname not in outputs
            outputs[fname] = data
    outputs.update(features("features.gltf"))

    files_meta = {name: desc for name, desc, _ in FILES}
    file_notes = {name: ORDER_NOTES[name] for name, _, _ in FILES if name in ORDER_NOTES}

    expected = {
        "description": "Every file under \"files\" must load to exactly these world-space "
                       "triangles (triangle order and vertex order as listed unless the file "
                       "says otherwise), with NORMAL (0,0,1) at every vertex and TEXCOORD_0 "
                       "(u, v) = (x, 1 - y). Strips: triangle i = (i, i+1, i+2) for even i, "
                       "(i+1, i, i+2) for odd i; fans: (0, i+1, i+2). A node transform with "
                       "negative determinant flips the winding as (i0,i1,i2) -> (i0,i2,i1). "
                       "Unless \"file_notes\" says otherwise for a file, order is exact and all "
                       "values are exact in float32 (\"order\": \"any\" = same triangle order, "
                       "each triangle a cyclic rotation of the expected one, same winding).",
        "triangles": [[list(v) for v in t] for t in EXPECTED_TRIANGLES],
        "normal": list(NORMAL),
        "uv": "u=x, v=1-y",
        "files": files_meta,
        "file_notes": file_notes,
        "features": FEATURES_EXPECTED,
    }
    outputs["expected.json"] = (to_json(expected) + "\n").encode("utf-8")

    for fname, data in sorted(outputs.items()):
        assert len(data) < 20 * 1024, fname
        with open(os.path.join(HERE, fname), "wb") as f:
            f.write(data)

    for name, _, _ in FILES:
        check_geometry(os.path.join(HERE, name), file_notes.get(name, {}))
    check_features(os.path.join(HERE, "features.gltf"))
    for fname in sorted(outputs):
        print("wrote %-36s %6d bytes" % (fname, len(outputs[fname])))


if __name__ == "__main__":
    main()
