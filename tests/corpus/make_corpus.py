#!/usr/bin/env python3
"""Write tests/corpus/*: broken glTF / GLB / OBJ inputs, plus README.md.

Why: kiln's scene loaders must reject bad input with a clear error message,
not crash, hang or bake garbage. Each file here is a small variant of one
valid scene (a quad made of two triangles: POSITION, NORMAL, TEXCOORD_0,
UNSIGNED_SHORT indices, one material) with exactly one thing wrong. The
exceptions are marked in the README table: "sniff" (a loader may load the file
by checking the content's magic or fail clearly) and "warning, loads".

README.md is generated from the same table as the files, so the two cannot
drift apart. Deterministic: rerunning rewrites byte-identical files.
Run: python3 tests/corpus/make_corpus.py
"""

import base64
import json
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
GENERATOR = "kiln tests/corpus/make_corpus.py"
FLOAT, USHORT = 5126, 5123
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963

POSITIONS = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 1.0, 0.0), (0.0, 1.0, 0.0)]
NORMALS = [(0.0, 0.0, 1.0)] * 4
UVS = [(0.0, 1.0), (1.0, 1.0), (1.0, 0.0), (0.0, 0.0)]
INDICES = [0, 1, 2, 0, 2, 3]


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


def pack_positions(positions):
    return b"".join(struct.pack("<3f", *p) for p in positions)


def base(positions_blob=None, indices=INDICES, mode=4, attributes=("NORMAL", "TEXCOORD_0")):
    """The valid quad scene. Returns (doc, bin) with no buffer uri set yet."""
    views, blob = [], bytearray()

    def view(data, target):
        while len(blob) % 4:
            blob.append(0)
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data),
                      "target": target})
        blob.extend(data)
        return len(views) - 1

    accessors = [{"bufferView": view(positions_blob or pack_positions(POSITIONS), ARRAY_BUFFER),
                  "componentType": FLOAT, "count": 4, "type": "VEC3",
                  "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]}]
    attrs = {"POSITION": 0}
    if "NORMAL" in attributes:
        accessors.append({"bufferView": view(b"".join(struct.pack("<3f", *n) for n in NORMALS),
                                             ARRAY_BUFFER),
                          "componentType": FLOAT, "count": 4, "type": "VEC3"})
        attrs["NORMAL"] = len(accessors) - 1
    if "TEXCOORD_0" in attributes:
        accessors.append({"bufferView": view(b"".join(struct.pack("<2f", *t) for t in UVS),
                                             ARRAY_BUFFER),
                          "componentType": FLOAT, "count": 4, "type": "VEC2"})
        attrs["TEXCOORD_0"] = len(accessors) - 1
    accessors.append({"bufferView": view(struct.pack("<%dH" % len(indices), *indices),
                                         ELEMENT_ARRAY_BUFFER),
                      "componentType": USHORT, "count": len(indices), "type": "SCALAR"})
    while len(blob) % 4:
        blob.append(0)
    doc = {
        "asset": {"version": "2.0", "generator": GENERATOR},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "quad", "mesh": 0}],
        "meshes": [{"name": "quad", "primitives": [
            {"attributes": attrs, "indices": len(accessors) - 1, "material": 0, "mode": mode}]}],
        "materials": [{"name": "grey", "pbrMetallicRoughness": {
            "baseColorFactor": [0.5, 0.5, 0.5, 1.0], "metallicFactor": 0.0}}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(blob)}],
    }
    return doc, bytes(blob)


def embed(doc, blob):
    doc["buffers"][0]["uri"] = ("data:application/octet-stream;base64,"
                                + base64.b64encode(blob).decode("ascii"))
    return doc


def gltf_text(doc):
    return (to_json(doc) + "\n").encode("utf-8")


def glb_bytes(doc, blob):
    j = json.dumps(doc, separators=(",", ":")).encode("utf-8")
    j += b" " * (-len(j) % 4)
    b = blob + b"\0" * (-len(blob) % 4)
    total = 12 + 8 + len(j) + 8 + len(b)
    return (struct.pack("<III", 0x46546C67, 2, total)
            + struct.pack("<II", len(j), 0x4E4F534A) + j
            + struct.pack("<II", len(b), 0x004E4942) + b)


def valid_gltf():
    return gltf_text(embed(*base()))


# Broken variants: each returns {filename: bytes} ------------------------------
def truncated():
    doc, blob = base()
    full = glb_bytes(doc, blob)
    json_len = struct.unpack_from("<I", full, 12)[0]
    bin_data_start = 12 + 8 + json_len + 8
    cut = full[:bin_data_start + len(blob) // 2]
    assert struct.unpack_from("<I", cut, 8)[0] == len(full) > len(cut)
    return {"truncated.glb": cut}


def bad_json():
    text = valid_gltf().decode("utf-8")
    marker = ',\n "scene": 0'
    assert text.count(marker) == 1
    return {"bad_json.gltf": text.replace(marker, '\n "scene": 0').encode("utf-8")}


def missing_buffer():
    doc, _ = base()
    doc["buffers"][0]["uri"] = "does_not_exist.bin"
    return {"missing_buffer.gltf": gltf_text(doc)}


def index_out_of_range():
    return {"index_out_of_range.gltf": gltf_text(embed(*base(indices=[0, 1, 2, 0, 2, 7])))}


def accessor_overflow():
    doc, blob = base(attributes=())
    doc["accessors"][0]["count"] = 100          # bufferView 0 holds 48 bytes = 4 vertices
    return {"accessor_overflow.gltf": gltf_text(embed(doc, blob))}


def bufferview_overflow():
    doc, blob = base()
    doc["bufferViews"][0]["byteOffset"] = 128   # 128 + 48 = 176 > buffer byteLength
    assert len(blob) == doc["buffers"][0]["byteLength"] == 140   # as the README says
    return {"bufferview_overflow.gltf": gltf_text(embed(doc, blob))}


def bad_float(name, bits):
    blob = bytearray(pack_positions(POSITIONS))
    struct.pack_into("<I", blob, 2 * 12 + 4, bits)    # vertex 2, y component
    doc, data = base(positions_blob=bytes(blob))
    del doc["accessors"][0]["min"], doc["accessors"][0]["max"]
    return {name: gltf_text(embed(doc, data))}


def no_triangles():
    doc, blob = base(indices=[0, 1, 1, 2, 2, 3, 3, 0], mode=1)
    return {"no_triangles.gltf": gltf_text(embed(doc, blob))}


def no_meshes():
    doc = {
        "asset": {"version": "2.0", "generator": GENERATOR},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "root", "children": [1]},
                  {"name": "camera", "camera": 0, "translation": [0.0, 0.0, 3.0]}],
        "cameras": [{"type": "perspective",
                     "perspective": {"yfov": 0.8, "aspectRatio": 1.0, "znear": 0.1, "zfar": 100.0}}],
    }
    return {"no_meshes.gltf": gltf_text(doc)}


BAD_PNG = b"\x89PNG\r\n\x1a\n" + bytes((i * 37 + 11) % 256 for i in range(32))
assert len(BAD_PNG) == 40


def textured(image):
    doc, blob = base()
    doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
    doc["textures"] = [{"source": 0}]
    doc["images"] = [image]
    return gltf_text(embed(doc, blob))


def bad_image():
    image = {"uri": "data:image/png;base64," + base64.b64encode(BAD_PNG).decode("ascii"),
             "mimeType": "image/png"}
    return {"bad_image.gltf": textured(image)}


def bad_image_external():
    return {"bad_image_external.gltf": textured({"uri": "bad_image_external.png"}),
            "bad_image_external.png": b"This is not a PNG image, only a line of text.\n"}


def empties():
    return {"empty.glb": b"", "empty.gltf": b""}


def wrong_extension():
    return {"wrong_extension.fbx": b"; This is not an FBX file and kiln does not read FBX.\n"}


def misnamed():
    doc, blob = base()
    return {"gltf_named_glb.glb": valid_gltf(),
            "glb_named_gltf.gltf": glb_bytes(doc, blob)}


def node_cycle():
    doc, blob = base()
    doc["nodes"] = [{"name": "a", "children": [1]}, {"name": "b", "mesh": 0, "children": [0]}]
    return {"node_cycle.gltf": gltf_text(embed(doc, blob))}


def bad_accessor_type():
    doc, blob = base()
    acc = doc["accessors"][0]
    acc["type"], acc["min"], acc["max"] = "VEC2", [0.0, 0.0], [1.0, 1.0]
    return {"bad_accessor_type.gltf": gltf_text(embed(doc, blob))}


def missing_material():
    doc, blob = base()
    doc["meshes"][0]["primitives"][0]["material"] = 99
    return {"negative_index.gltf": gltf_text(embed(doc, blob))}


OBJ_HEAD = "# %s: broken input for kiln's OBJ loader\n" % GENERATOR


def objs():
    return {
        "obj_bad.obj": (OBJ_HEAD + "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 99\n").encode("ascii"),
        "obj_missing_mtl.obj": (OBJ_HEAD + "mtllib nope.mtl\no quad\n"
                                "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\n"
                                "usemtl grey\nf 1//1 2//1 3//1\nf 1//1 3//1 4//1\n").encode("ascii"),
        "obj_nan.obj": (OBJ_HEAD + "v nan 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n").encode("ascii"),
    }


# (files, what is wrong, what the loader should report, expected outcome)
TABLE = [
    (truncated, ["truncated.glb"],
     "valid GLB cut in the middle of the BIN chunk; the header's length still gives the full size",
     "file shorter than the GLB header's length / BIN chunk truncated", "fail"),
    (bad_json, ["bad_json.gltf"],
     "JSON syntax error: the ',' between the \"asset\" and \"scene\" members is missing",
     "JSON parse error, with line/column", "fail"),
    (missing_buffer, ["missing_buffer.gltf"],
     "buffer 0 uri is \"does_not_exist.bin\", which does not exist",
     "cannot open buffer file does_not_exist.bin", "fail"),
    (index_out_of_range, ["index_out_of_range.gltf"],
     "index value 7 in a primitive with 4 vertices",
     "index 7 out of range (vertex count 4)", "fail"),
    (accessor_overflow, ["accessor_overflow.gltf"],
     "POSITION accessor count 100 (1200 bytes) but its bufferView holds 48 bytes (4 vertices)",
     "accessor 0 reads past the end of bufferView 0", "fail"),
    (bufferview_overflow, ["bufferview_overflow.gltf"],
     "bufferView 0 byteOffset 128 + byteLength 48 = 176 > buffer byteLength 140",
     "bufferView 0 exceeds buffer 0", "fail"),
    (lambda: bad_float("nan_positions.gltf", 0x7FC00000), ["nan_positions.gltf"],
     "vertex 2's y is a float32 NaN (0x7FC00000); POSITION min/max omitted",
     "non-finite vertex position (NaN) in mesh \"quad\"", "fail"),
    (lambda: bad_float("inf_positions.gltf", 0x7F800000), ["inf_positions.gltf"],
     "vertex 2's y is float32 +Inf (0x7F800000); POSITION min/max omitted",
     "non-finite vertex position (Inf) in mesh \"quad\"", "fail"),
    (no_triangles, ["no_triangles.gltf"],
     "the only primitive has mode 1 (LINES); no triangles anywhere",
     "scene has no triangles (line primitive skipped)", "fail"),
    (no_meshes, ["no_meshes.gltf"],
     "valid scene with two nodes (one a camera) and no meshes at all",
     "scene has no meshes / no triangles", "fail"),
    (bad_image, ["bad_image.gltf"],
     "baseColorTexture image is a data URI (mimeType image/png) of 40 bytes: the PNG "
     "signature followed by garbage",
     "cannot decode image 0 (corrupt PNG)", "fail"),
    (bad_image_external, ["bad_image_external.gltf", "bad_image_external.png"],
     "baseColorTexture image uri \"bad_image_external.png\" is a text file, not an image",
     "cannot decode image bad_image_external.png", "fail"),
    (empties, ["empty.glb", "empty.gltf"], "0-byte file",
     "empty file (no GLB header / no JSON)", "fail"),
    (wrong_extension, ["wrong_extension.fbx"], "unsupported file extension .fbx (text inside)",
     "unsupported file format '.fbx' (expected .gltf, .glb or .obj)", "fail"),
    (misnamed, ["gltf_named_glb.glb"],
     "valid .gltf JSON text saved with a .glb extension",
     "not a GLB file (bad magic); a loader that sniffs the content may load it instead",
     "sniff"),
    (None, ["glb_named_gltf.gltf"],
     "valid binary GLB saved with a .gltf extension",
     "either loads (the 'glTF' magic was sniffed) or fails clearly: not JSON / looks like GLB",
     "sniff"),
    (node_cycle, ["node_cycle.gltf"],
     "node 0's children are [1] and node 1's children are [0]; scene nodes [0]",
     "node hierarchy has a cycle (must not hang or overflow the stack)", "fail"),
    (bad_accessor_type, ["bad_accessor_type.gltf"],
     "POSITION accessor has type \"VEC2\"",
     "POSITION must be a VEC3 accessor", "fail"),
    (missing_material, ["negative_index.gltf"],
     "the primitive's material index is 99; there is only 1 material",
     "material index 99 out of range", "fail"),
    (objs, ["obj_bad.obj"], "face \"f 1 2 99\" with only 3 vertices",
     "OBJ face references vertex 99 of 3", "fail"),
    (None, ["obj_missing_mtl.obj"], "\"mtllib nope.mtl\": that file does not exist",
     "warning: cannot open material library nope.mtl; the mesh loads with a default material",
     "warning, loads"),
    (None, ["obj_nan.obj"], "vertex \"v nan 0 0\"",
     "non-finite vertex position (NaN) in the OBJ", "fail"),
]


def readme():
    lines = [
        "# Broken-input corpus",
        "",
        "Every file here is a small variant of one valid scene (a quad made of two",
        "triangles) with one thing wrong. kiln's loaders must reject each file with",
        "a clear error, and must not crash, hang or bake garbage. Three files are",
        "exceptions: in the Expected column, **sniff** means the loader may load the",
        "file by checking the content's magic or may fail clearly, and **warning,",
        "loads** means the file must load and a warning must be logged.",
        "",
        "The wording under \"Loader should report\" is a guide and does not have to",
        "match exactly. The message must name the problem.",
        "",
        "| File | What is wrong | Loader should report | Expected |",
        "| --- | --- | --- | --- |",
    ]
    for _, names, wrong, report, outcome in TABLE:
        for name in names:
            if name.endswith(".png") and name.startswith("bad_image_external"):
                continue
            extra = " (with `bad_image_external.png`)" if name == "bad_image_external.gltf" else ""
            lines.append("| `%s`%s | %s | %s | %s |" % (name, extra, wrong, report, outcome))
    lines += [
        "",
        "Notes:",
        "",
        "- kiln sniffs both misnamed files (`gltf_named_glb.glb`, `glb_named_gltf.gltf`):",
        "  it reads them for what they hold and warns (`wrong_extension`). A truly",
        "  unsupported extension (`wrong_extension.fbx`) is refused.",
        "- `nan_positions.gltf` and `inf_positions.gltf` leave out POSITION",
        "  `min`/`max` because JSON cannot represent NaN or Inf, which also makes",
        "  them invalid glTF. A loader should still name the non-finite value",
        "  instead of only the missing bounds.",
        "- `negative_index.gltf`: despite the name, its fault is an out-of-range",
        "  material index (99), not a negative one.",
        "",
        "## Regenerating",
        "",
        "```sh",
        "python3 tests/corpus/make_corpus.py",
        "```",
        "",
        "The script uses only the Python 3 standard library. It is deterministic and",
        "writes this README from the same table as the files.",
        "",
    ]
    return "\n".join(lines).encode("utf-8")


def main():
    outputs = {}
    listed = set()
    for fn, names, _, _, _ in TABLE:
        listed.update(names)
        if fn is not None:
            for name, data in fn().items():
                assert name not in outputs
                outputs[name] = data
    assert set(outputs) == listed, sorted(set(outputs) ^ listed)
    outputs["README.md"] = readme()
    # sanity: the variants that claim to be valid really parse
    json.loads(outputs["gltf_named_glb.glb"])
    assert outputs["glb_named_gltf.gltf"][:4] == b"glTF"
    for name, data in sorted(outputs.items()):
        assert len(data) < 20 * 1024, name
        with open(os.path.join(HERE, name), "wb") as f:
            f.write(data)
        print("wrote %-28s %6d bytes" % (name, len(data)))


if __name__ == "__main__":
    main()
