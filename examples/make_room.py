#!/usr/bin/env python3
"""Writes examples/room.gltf: the demo's scene, a 6 x 3 x 6 m room (metres, glTF axes, the viewer's
eyes at the origin, 1.6 m above the floor) with three posters on the front wall and a shelf, each
with TEXCOORD_0 so that each can carry an Attention Texture. Standard library only.

    python3 examples/make_room.py examples/room.gltf
"""
import base64
import json
import struct
import sys


def quad(cx, cy, cz, w, h, facing):
    """Four corners and UVs of a w x h rectangle centred at (cx, cy, cz), facing +Z or -Z."""
    x, y = w / 2, h / 2
    if facing == "+z":
        p = [(cx - x, cy - y, cz), (cx + x, cy - y, cz), (cx + x, cy + y, cz), (cx - x, cy + y, cz)]
    else:
        p = [(cx + x, cy - y, cz), (cx - x, cy - y, cz), (cx - x, cy + y, cz), (cx + x, cy + y, cz)]
    return p, [(0, 0), (1, 0), (1, 1), (0, 1)], [0, 1, 2, 0, 2, 3]


def box(sx, sy, sz, inward):
    """A box centred at the origin with one UV island per face, laid out in a 3 x 2 grid."""
    x, y, z = sx / 2, sy / 2, sz / 2
    faces = [  # corners counter-clockwise seen from outside
        [(-x, -y, z), (x, -y, z), (x, y, z), (-x, y, z)],
        [(x, -y, -z), (-x, -y, -z), (-x, y, -z), (x, y, -z)],
        [(x, -y, z), (x, -y, -z), (x, y, -z), (x, y, z)],
        [(-x, -y, -z), (-x, -y, z), (-x, y, z), (-x, y, -z)],
        [(-x, y, z), (x, y, z), (x, y, -z), (-x, y, -z)],
        [(-x, -y, -z), (x, -y, -z), (x, -y, z), (-x, -y, z)],
    ]
    pos, uv, idx = [], [], []
    for f, corners in enumerate(faces):
        u0, v0 = (f % 3) / 3, (f // 3) / 2
        b = len(pos)
        pos += corners
        uv += [(u0 + 0.01, v0 + 0.01), (u0 + 0.32, v0 + 0.01), (u0 + 0.32, v0 + 0.49), (u0 + 0.01, v0 + 0.49)]
        idx += [b, b + 2, b + 1, b, b + 3, b + 2] if inward else [b, b + 1, b + 2, b, b + 2, b + 3]
    return pos, uv, idx


def main(path):
    meshes = {
        "Room": box(6, 3, 6, inward=True),
        "Poster.A": quad(-0.9, 0.1, 0, 0.6, 0.8, "+z"),
        "Poster.B": quad(0.0, 0.1, 0, 0.6, 0.8, "+z"),
        "Poster.C": quad(0.9, 0.1, 0, 0.6, 0.8, "+z"),
        "Shelf": box(1.2, 0.8, 0.4, inward=False),
    }
    placement = {"Room": (0, -0.1, 0), "Poster.A": (0, 0, -2.98), "Poster.B": (0, 0, -2.98),
                 "Poster.C": (0, 0, -2.98), "Shelf": (1.8, -1.2, -2.5)}
    blob = b""
    views, accessors, gmeshes, nodes = [], [], [], []
    for name, (pos, uv, idx) in meshes.items():
        first = len(accessors)
        for data, fmt, kind, target in ((pos, "3f", "VEC3", 34962), (uv, "2f", "VEC2", 34962), (idx, "I", "SCALAR", 34963)):
            raw = b"".join(struct.pack("<" + fmt, *(v if isinstance(v, tuple) else (v,))) for v in data)
            views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(raw), "target": target})
            acc = {"bufferView": len(views) - 1, "componentType": 5125 if kind == "SCALAR" else 5126,
                   "count": len(data), "type": kind}
            if kind == "VEC3":
                acc["min"] = [min(p[k] for p in pos) for k in range(3)]
                acc["max"] = [max(p[k] for p in pos) for k in range(3)]
            accessors.append(acc)
            blob += raw
        gmeshes.append({"name": name, "primitives": [
            {"attributes": {"POSITION": first, "TEXCOORD_0": first + 1}, "indices": first + 2, "mode": 4}]})
        nodes.append({"name": name, "mesh": len(gmeshes) - 1, "translation": list(placement[name])})
    doc = {
        "asset": {"version": "2.0", "generator": "regard examples/make_room.py"},
        "scene": 0,
        "scenes": [{"nodes": list(range(len(nodes)))}],
        "nodes": nodes,
        "meshes": gmeshes,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
    }
    with open(path, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "examples/room.gltf")
