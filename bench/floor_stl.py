"""A flat square floor [0, L]² at z = 0 as a binary STL of an n x n grid of squares, each split
into two facets facing +z (for bench/mesh_floor.py and bench/mesh_bin.py)."""
import struct


def write_floor(path, n, length):
    """Writes the floor of 2 n² facets to `path`; returns the number of facets."""
    facets = []
    for i in range(n):
        for j in range(n):
            x0, x1 = length * i / n, length * (i + 1) / n
            y0, y1 = length * j / n, length * (j + 1) / n
            facets.append(((x0, y0, 0), (x1, y0, 0), (x1, y1, 0)))
            facets.append(((x0, y0, 0), (x1, y1, 0), (x0, y1, 0)))
    with open(path, "wb") as f:
        f.write(b"\0" * 80 + struct.pack("<I", len(facets)))
        for t in facets:
            f.write(struct.pack("<3f", 0, 0, 1))
            for p in t:
                f.write(struct.pack("<3f", *p))
            f.write(b"\0\0")
    return len(facets)
