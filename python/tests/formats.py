"""Readers of the files imp4c writes, for comparing them with arrays."""

import numpy as np


def read_pfm(path):
    """A PFM depth map as a float32 array (rows top first)."""
    data = open(path, "rb").read()
    header, rest = data.split(b"\n", 1)
    assert header == b"Pf"
    size, rest = rest.split(b"\n", 1)
    scale, body = rest.split(b"\n", 1)
    width, height = map(int, size.split())
    assert float(scale) < 0, "little-endian"
    rows = np.frombuffer(body, dtype="<f4").reshape(height, width)
    return rows[::-1]


def read_nrrd(path):
    """An NRRD volume's header fields and raw body as an array of its sizes
    (reversed: the first size runs fastest)."""
    data = open(path, "rb").read()
    header, body = data.split(b"\n\n", 1)
    fields = {}
    for line in header.decode().splitlines()[1:]:
        if ": " in line and not line.startswith("#"):
            key, value = line.split(": ", 1)
            fields[key] = value
    assert fields["encoding"] == "raw" and fields["endian"] == "little"
    dtype = {"float": "<f4", "uchar": "u1"}[fields["type"]]
    sizes = [int(s) for s in fields["sizes"].split()]
    return fields, np.frombuffer(body, dtype=dtype).reshape(sizes[::-1])
