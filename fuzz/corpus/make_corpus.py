#!/usr/bin/env python3
"""Writes the seed corpora of the fuzz targets (fuzz/corpus/<target>/seed_*).

Deterministic (fixed random seed): rerunning rewrites the same files. Crash
reproducers found later live next to the seeds as crash_* files and are not
touched by this script. Every seed is small and made here; none is a copy of
a real data file.
"""
import os
import random
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
rng = random.Random(20261213)


def write(target, name, data):
    d = os.path.join(HERE, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "seed_" + name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


# --- patch_decode_fuzz: records of core/patch_encoding.hpp ------------------
def record(surface, bound, slots):
    return bytes([1, surface, bound, 0]) + struct.pack("<%df" % len(slots), *slots)


pose = [0.1, -0.2, 0.3, 0.05, -0.02, 0.9]
write("patch_decode_fuzz", "plane_ellipse", record(0, 1, [0, 0, 0.04, 0.03] + pose))
write("patch_decode_fuzz", "elliptic_ellipse", record(1, 1, [5, 12, 0.04, 0.03] + pose))
write("patch_decode_fuzz", "hyperbolic_ellipse", record(2, 1, [-5, 12, 0.04, 0.03] + pose))
write("patch_decode_fuzz", "cylindric_rectangle", record(3, 2, [0, 20, 0.05, 0.02] + pose))
write("patch_decode_fuzz", "circular_circle", record(4, 0, [10, 10, 0.04, 0] + pose))
write("patch_decode_fuzz", "sphere_circle", record(5, 0, [25, 25, 0.03, 0] + pose))
write("patch_decode_fuzz", "cylinder_rectangle", record(6, 2, [0, 25, 0.05, 0.02] + pose))
write("patch_decode_fuzz", "plane_quad", record(0, 3, [0.03, 0.05, 0.04, 0.02] + pose + [1.2]))
write("patch_decode_fuzz", "two_records", record(1, 1, [5, 12, 0.04, 0.03] + pose) + record(4, 0, [10, 10, 0.04, 0] + pose))
write("patch_decode_fuzz", "truncated", record(1, 1, [5, 12, 0.04, 0.03] + pose)[:30])
write("patch_decode_fuzz", "pi_rotation", record(0, 0, [0, 0, 0.04, 0, 3.14159265, 0, 0, 0, 0, 1]))

# --- stage_spec_fuzz: refinement stage specs, ';'-separated -----------------
for i, text in enumerate([
    "validation",
    "validation:max_residual=0.01",
    "orientation:max_z_angle_deg=30,max_y_angle_deg=45,centre_direction=toward_centre",
    "grasp_frame:align_symmetric=true;curvature:hand_half_size_m=0.05,curvature_factor=1.5,require_convex=false",
    "reachability:turn_deg=90,intermediate_poses=3,ik.max_iterations=100,ik.position_tolerance=1e-4",
    "min_torque:score=sum,min_inverse_condition=0.01,guard_turned=true;object_update:distance=euclidean",
    "validation;grasp_frame;orientation;curvature;reachability;min_torque;object_update",
    "orientation:max_z_angle_deg=nan",
    "curvature:curvature_factor=1e999",
    "reachability:intermediate_poses=-2147483649",
]):
    write("stage_spec_fuzz", "%02d" % i, text)


# --- fit_fuzz: option bytes, point mode, points (see fit_fuzz.cpp) ----------
def fit_input(opts, mode, per_point, n, kind):
    # opts: residual/loss/centre bits, forced types, min_points; then the
    # u32 of max_points, max_iterations, significance, viewpoint (10 bytes).
    a, b, c, extra, iters, signif, view = opts
    out = bytes([a, b, c]) + struct.pack("<I", extra) + bytes([iters, signif, view, per_point, mode & 0xFF])
    for _ in range(n):
        if kind == "smooth":
            out += bytes([rng.randrange(48, 96)] + [rng.randrange(256) for _ in range(4)])
        else:
            out += bytes([rng.randrange(96, 256)] + [rng.randrange(256) for _ in range(7)])
    return out


write("fit_fuzz", "auto_smooth", fit_input([0, 0xFF, 4, 10, 40, 255, 1], 1, 0, 60, "smooth"))
write("fit_fuzz", "geometric_huber", fit_input([3, 0xFF, 4, 10, 40, 255, 1], 1, 0, 40, "smooth"))
write("fit_fuzz", "free_centre_cauchy", fit_input([8 | 4, 0xFF, 2, 20, 40, 255, 0], 2, 0, 50, "smooth"))
write("fit_fuzz", "forced_sphere_circle", fit_input([0, 0x05, 4, 10, 40, 255, 1], 1, 0, 50, "smooth"))
write("fit_fuzz", "forced_plane_quad", fit_input([0, 0x30, 4, 10, 40, 255, 1], 1, 0, 50, "smooth"))
write("fit_fuzz", "per_point_covariance", fit_input([0, 0xFF, 4, 10, 40, 255, 1], 1, 1, 40, "smooth") +
      bytes(rng.randrange(256) for _ in range(200)))
write("fit_fuzz", "hostile_points", fit_input([0, 0xFF, 0, 10, 40, 255, 1], 3, 0, 40, "fresh"))
write("fit_fuzz", "few_points", fit_input([0, 0xFF, 7, 0, 40, 255, 1], 0, 0, 5, "smooth"))


# --- organized_fuzz: grid, intrinsics, scene, edits ------------------------
def organized_input(opt, w, h, bumps, edits):
    out = bytes([opt, 1]) + struct.pack("<I", w - 2) + struct.pack("<I", h - 2)
    out += bytes([128, 128, 128, 40, 128, 128, len(bumps)])
    for b in bumps:
        out += bytes(b)
    for _ in range(edits):
        out += bytes([rng.randrange(256), rng.randrange(256), rng.randrange(256)])
    return out


write("organized_fuzz", "flat", organized_input(0x10, 64, 48, [], 0))
write("organized_fuzz", "bumps_holes", organized_input(0x23, 80, 60, [[100, 100, 120, 200, 0], [30, 200, 60, 40, 0]], 60))
write("organized_fuzz", "ring", organized_input(0x45, 96, 72, [[128, 128, 200, 230, 1]], 20))
write("organized_fuzz", "tiny", organized_input(0x01, 2, 2, [], 2))
write("organized_fuzz", "many_edits", organized_input(0x87, 32, 24, [[128, 128, 100, 250, 0]], 300))


# --- pcd_fuzz: small PCD files ---------------------------------------------
def pcd_header(fields, sizes, types, w, h, data, extra_counts=None):
    counts = extra_counts or [1] * len(fields)
    return ("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS %s\nSIZE %s\nTYPE %s\nCOUNT %s\n"
            "WIDTH %d\nHEIGHT %d\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA %s\n" %
            (" ".join(fields), " ".join(map(str, sizes)), " ".join(types), " ".join(map(str, counts)), w, h, w * h, data))


def grid(w, h):
    pts = []
    for v in range(h):
        for u in range(w):
            pts.append(((u - w / 2) * 0.01, (v - h / 2) * 0.01, 1.0 + 0.001 * u))
    return pts


w, h = 4, 3
pts = grid(w, h)
ascii_body = "".join("%g %g %g\n" % p for p in pts)
write("pcd_fuzz", "ascii_xyz", pcd_header(["x", "y", "z"], [4, 4, 4], ["F", "F", "F"], w, h, "ascii") + ascii_body)
ascii_rgbl = "".join("%g %g %g %d %d\n" % (p + (0x00ff8040, i % 30)) for i, p in enumerate(pts))
write("pcd_fuzz", "ascii_rgb_label",
      pcd_header(["x", "y", "z", "rgb", "label"], [4, 4, 4, 4, 4], ["F", "F", "F", "U", "U"], w, h, "ascii") + ascii_rgbl)
binary = b"".join(struct.pack("<fffI", *(p + (i % 25,))) for i, p in enumerate(pts))
write("pcd_fuzz", "binary_label", pcd_header(["x", "y", "z", "label"], [4, 4, 4, 4], ["F", "F", "F", "U"], w, h,
                                             "binary").encode() + binary)
write("pcd_fuzz", "binary_truncated", pcd_header(["x", "y", "z", "label"], [4, 4, 4, 4], ["F", "F", "F", "U"], w, h,
                                                 "binary").encode() + binary[:37])
binary_d = b"".join(struct.pack("<ddd", *p) for p in pts)
write("pcd_fuzz", "binary_double", pcd_header(["x", "y", "z"], [8, 8, 8], ["F", "F", "F"], w, h, "binary").encode() + binary_d)
binary_nan = b"".join(struct.pack("<fff", float("nan"), float("nan"), float("nan")) for _ in pts)
write("pcd_fuzz", "binary_all_nan", pcd_header(["x", "y", "z"], [4, 4, 4], ["F", "F", "F"], w, h, "binary").encode() + binary_nan)
write("pcd_fuzz", "unorganized", pcd_header(["x", "y", "z"], [4, 4, 4], ["F", "F", "F"], 12, 1, "ascii") + ascii_body)
write("pcd_fuzz", "no_z", pcd_header(["x", "y"], [4, 4], ["F", "F"], w, h, "ascii") +
      "".join("%g %g\n" % p[:2] for p in pts))
write("pcd_fuzz", "int16_xyz", pcd_header(["x", "y", "z"], [2, 2, 2], ["I", "I", "I"], w, h, "ascii") +
      "".join("%d %d %d\n" % (i, -i, 1000) for i in range(w * h)))
write("pcd_fuzz", "counted_field", pcd_header(["x", "y", "z", "n"], [4, 4, 4, 4], ["F", "F", "F", "F"], w, h, "ascii",
                                              [1, 1, 1, 3]) + "".join("%g %g %g 0 0 1\n" % p for p in pts))
write("pcd_fuzz", "compressed_garbage", pcd_header(["x", "y", "z"], [4, 4, 4], ["F", "F", "F"], w, h,
                                                   "binary_compressed").encode() + struct.pack("<II", 48, 144) + bytes(48))
write("pcd_fuzz", "header_only", pcd_header(["x", "y", "z"], [4, 4, 4], ["F", "F", "F"], 640, 480, "binary"))
write("pcd_fuzz", "empty", b"")
