#!/usr/bin/env python3
"""Writes seed corpora into fuzz/corpus/<target>/ (not committed).

Small valid files of every format and dialect, written here, plus the
shared meshes under 16 KiB from ../shared/data/meshes (or $BALLCOVER_DATA)
of the matching extension. Run from anywhere: python3 fuzz/seeds.py
"""
import os, struct, pathlib, random

HERE = pathlib.Path(__file__).resolve().parent
CORPUS = HERE / "corpus"
DATA = pathlib.Path(os.environ.get("BALLCOVER_DATA", HERE.parent.parent / "shared" / "data" / "meshes"))

TET_V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
TET_F = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
CUBE_V = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
CUBE_Q = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]


def put(target, name, data):
    d = CORPUS / target
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(data if isinstance(data, bytes) else data.encode())


def obj(v, f, neg=False):
    s = "# seed\no cube\n" + "".join(f"v {x} {y} {z}\n" for x, y, z in v)
    s += "vn 0 0 1\nvt 0 0\n"
    for face in f:
        if neg:
            s += "f " + " ".join(str(i - len(v)) for i in face) + "\n"
        else:
            s += "f " + " ".join(f"{i + 1}/1/1" for i in face) + "\n"
    return s


def off(v, f):
    return f"OFF\n# c\n{len(v)} {len(f)} 0\n" + "".join(f"{x} {y} {z}\n" for x, y, z in v) + \
        "".join(f"{len(q)} " + " ".join(map(str, q)) + "\n" for q in f)


def ply_ascii(v, f):
    h = f"ply\nformat ascii 1.0\ncomment c\nelement vertex {len(v)}\nproperty float x\nproperty float y\nproperty float z\n"
    h += f"element face {len(f)}\nproperty list uchar int vertex_indices\nend_header\n"
    return h + "".join(f"{x} {y} {z}\n" for x, y, z in v) + "".join(f"{len(q)} " + " ".join(map(str, q)) + "\n" for q in f)


def ply_bin(v, f, end, vt="float", it="int", ct="uchar", extra=False):
    e = "<" if end == "little" else ">"
    code = {"float": "f", "double": "d", "int": "i", "uint": "I", "uchar": "B", "ushort": "H", "short": "h"}
    h = f"ply\nformat binary_{end}_endian 1.0\nelement vertex {len(v)}\nproperty {vt} x\nproperty {vt} y\nproperty {vt} z\n"
    if extra:
        h += "property uchar red\n"
    h += f"element face {len(f)}\nproperty list {ct} {it} vertex_indices\nend_header\n"
    b = h.encode()
    for p in v:
        b += struct.pack(e + code[vt] * 3, *p)
        if extra:
            b += b"\x7f"
    for q in f:
        b += struct.pack(e + code[ct], len(q)) + struct.pack(e + code[it] * len(q), *q)
    return b


def tris(f):
    out = []
    for q in f:
        for k in range(1, len(q) - 1):
            out.append((q[0], q[k], q[k + 1]))
    return out


def stl_ascii(v, f):
    s = "solid s\n"
    for t in tris(f):
        s += " facet normal 0 0 0\n  outer loop\n" + "".join(f"   vertex {v[i][0]} {v[i][1]} {v[i][2]}\n" for i in t)
        s += "  endloop\n endfacet\n"
    return s + "endsolid s\n"


def stl_bin(v, f):
    t = tris(f)
    b = b"binary seed".ljust(80, b" ") + struct.pack("<I", len(t))
    for tr in t:
        b += struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *v[i]) for i in tr) + b"\0\0"
    return b


def main():
    for name, (v, f) in {"tet": (TET_V, TET_F), "cube": (CUBE_V, CUBE_Q)}.items():
        put("read_obj", f"{name}.obj", obj(v, f))
        put("read_obj", f"{name}_neg.obj", obj(v, f, neg=True))
        put("read_off", f"{name}.off", off(v, f))
        put("read_ply", f"{name}_ascii.ply", ply_ascii(v, f))
        put("read_ply", f"{name}_le.ply", ply_bin(v, f, "little"))
        put("read_ply", f"{name}_be.ply", ply_bin(v, f, "big", vt="double", it="uint", ct="uchar", extra=True))
        put("read_stl", f"{name}_ascii.stl", stl_ascii(v, f))
        put("read_stl", f"{name}_bin.stl", stl_bin(v, f))
    exts = {"obj": "read_obj", "stl": "read_stl", "ply": "read_ply", "off": "read_off"}
    if DATA.is_dir():
        for p in sorted(DATA.rglob("*")):
            t = exts.get(p.suffix.lower().lstrip("."))
            if t and p.is_file() and p.stat().st_size <= 16384:
                put(t, "shared_" + p.name, p.read_bytes())

    # validate: flags, n-4, coords (b % 4), triangles (b % n).
    def vmesh(v, f, flags=0):
        return bytes([flags, len(v) - 4]) + bytes(c for p in v for c in p) + bytes(i for t in f for i in t)
    put("validate", "tet", vmesh(TET_V, TET_F))
    put("validate", "tet_inward", vmesh(TET_V, [(a, c, b) for a, b, c in TET_F], 1))
    put("validate", "cube", vmesh(CUBE_V[:8][:10], tris(CUBE_Q)[:16]))
    oct_v = [(2, 1, 1), (0, 1, 1), (1, 2, 1), (1, 0, 1), (1, 1, 2), (1, 1, 0)]
    oct_f = [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5), (0, 3, 5)]
    put("validate", "octahedron", vmesh(oct_v, oct_f, 2))
    put("validate", "flat", vmesh([(0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0)], [(0, 1, 2), (0, 2, 1), (1, 3, 2), (1, 2, 3)]))

    # delaunay: mode, param, data.
    rnd = random.Random(7)
    put("delaunay", "cube_grid", bytes([0, 0]) + bytes(c for p in CUBE_V for c in p))
    put("delaunay", "grid27", bytes([0, 0]) + bytes(c for x in range(3) for y in range(3) for z in range(3) for c in (x, y, z)))
    put("delaunay", "grid64_scaled", bytes([1, 5]) + bytes(rnd.randrange(256) for _ in range(3 * 64)))
    put("delaunay", "flat", bytes([0, 0]) + bytes([0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 2, 3, 0]))
    put("delaunay", "dups", bytes([4, 0]) + bytes([0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, 0]))
    put("delaunay", "raw", bytes([2, 0]) + b"".join(struct.pack("<3d", rnd.uniform(-9, 9), rnd.uniform(-9, 9), rnd.uniform(-9, 9)) for _ in range(20)))
    put("delaunay", "perturbed", bytes([3, 3]) + bytes(rnd.randrange(256) for _ in range(6 * 30)))

    # cover: points, balls, variant, 3 bytes per ball.
    for k in range(6):
        np_, nb = rnd.randrange(1, 25), rnd.randrange(1, 13)
        put("cover", f"rand{k}", bytes([np_ - 1, nb - 1, k]) + bytes(rnd.randrange(256) for _ in range(3 * nb)))

    # label: dims, fill bits, queries.
    for k, (d, bits) in enumerate([(0, 1), (26, 0x7ffffff), (26, 0x7ffffff ^ (1 << 13)), (13, 0x3f), (4, 0x1f)]):
        put("label", f"shape{k}", bytes([d]) + struct.pack("<I", bits) + bytes(rnd.randrange(256) for _ in range(4 * 16)))


if __name__ == "__main__":
    main()
