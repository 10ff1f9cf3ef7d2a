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
