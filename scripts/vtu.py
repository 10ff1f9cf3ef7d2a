"""Reads the arrays of a VTU file as plydem writes it: ASCII, or binary with zlib
compression (deal.II's writer, base64 of a block header then the compressed blocks)."""
import base64
import re
import struct
import zlib


def _decode(text, dtype):
    text = "".join(text.split())
    head = base64.b64decode(text[:8])
    n_blocks = struct.unpack("<I", head[:4])[0]
    header_bytes = 4 * (3 + n_blocks)
    header_chars = 4 * ((header_bytes + 2) // 3)
    header = struct.unpack(f"<{3 + n_blocks}I", base64.b64decode(text[:header_chars]))
    data = base64.b64decode(text[header_chars:])
    raw, at = b"", 0
    for size in header[3:]:
        raw += zlib.decompress(data[at:at + size])
        at += size
    code = {"Float32": "f", "Float64": "d", "Int32": "i", "UInt32": "I", "Int64": "q", "UInt8": "B"}[dtype]
    n = len(raw) // struct.calcsize(code)
    return list(struct.unpack(f"<{n}{code}", raw))


def arrays(path):
    """{name: list of numbers} of every DataArray; the points are under 'Points'.
    deal.II writes fields as 32-bit floats: 7 significant digits."""
    text = open(path).read()
    # An empty piece has no points and no cells.
    result = {"Points": [], "connectivity": [], "offsets": []}
    for m in re.finditer(r"<DataArray([^>]*)>(.*?)</DataArray>", text, re.S):
        attrs, body = m.group(1), m.group(2)
        name = re.search(r'Name="([^"]*)"', attrs)
        dtype = re.search(r'type="([^"]*)"', attrs).group(1)
        key = name.group(1) if name else "Points"
        if 'format="binary"' in attrs and body.strip():
            result[key] = _decode(body, dtype)
        else:
            result[key] = [float(x) for x in body.split()]
    return result


def cells(a):
    """The point ids of each cell of @p a (what arrays() returns)."""
    off = [int(e) for e in a["offsets"]]
    conn = a["connectivity"]
    return [[int(v) for v in conn[s:e]] for s, e in zip([0] + off[:-1], off)]


def cell_value(a, name, c, ids):
    """Cell @p c's value of field @p name: its cell datum, or for point data (plydem writes
    interface and crack fields constant on each face) the value at its first point @p ids[0]."""
    v = a[name]
    return v[c] if len(v) == len(a["offsets"]) else v[ids[0]]


def frames(directory, stem):
    """The numbered frames stem_NNNNN.* of @p directory, in order (not 'last_good')."""
    import os
    return sorted(f for f in os.listdir(directory)
                  if f.startswith(stem + "_") and os.path.splitext(f)[0][len(stem) + 1:].isdigit())


def ring(points, ids, a=0, b=1):
    """@p ids ordered round their centre in the plane of coordinates @p a and @p b (the
    corners of a flat face, for drawing it as a polygon)."""
    import math
    ca = sum(points[3 * i + a] for i in ids) / len(ids)
    cb = sum(points[3 * i + b] for i in ids) / len(ids)
    return sorted(ids, key=lambda i: math.atan2(points[3 * i + b] - cb, points[3 * i + a] - ca))
