#!/usr/bin/python3
"""Off-screen video of a deploy_sim run: DIR/frames/*.vtp -> DIR/deployment.avi (needs no display).

usage: scripts/render_video.py DIR [--field pressure|strain|member] [--fps 20]

Each frame is drawn by matplotlib (Agg) as shaded triangles coloured by a cell field, with a
fixed camera and axis box fitted to the whole run, then encoded by ffmpeg (MPEG-4 in AVI).
"""
import argparse
import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

ARRAY = re.compile(r'<DataArray([^>]*)>(.*?)</DataArray>', re.S)


def read_vtp(path):
    """Points (n x 3), triangles (t x 3) and cell fields of an ASCII .vtp file."""
    text = open(path).read()
    points = tris = None
    cells = {}
    sections = {name: text.find(f"<{name}>") for name in ("Points", "Polys", "CellData", "PointData")}
    for m in ARRAY.finditer(text):
        attrs, body = m.group(1), m.group(2)
        name = re.search(r'Name="([^"]*)"', attrs)
        name = name.group(1) if name else ""
        values = np.array(body.split(), dtype=float)
        pos = m.start()
        owner = max((s for s in sections.items() if 0 <= s[1] <= pos), key=lambda s: s[1], default=(None, 0))[0]
        if owner == "Points":
            points = values.reshape(-1, 3)
        elif owner == "Polys" and name == "connectivity":
            tris = values.astype(int).reshape(-1, 3)
        elif owner == "CellData":
            comps = re.search(r'NumberOfComponents="(\d+)"', attrs)
            if comps is None or int(comps.group(1)) == 1:
                cells[name] = values
    return points, tris, cells


def timestamps(run):
    pvd = os.path.join(run, "deployment.pvd")
    times = {}
    if os.path.exists(pvd):
        for m in re.finditer(r'timestep="([^"]+)"[^>]*file="([^"]+)"', open(pvd).read()):
            times[os.path.basename(m.group(2))] = float(m.group(1))
    return times


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("run")
    ap.add_argument("--field", default="pressure")
    ap.add_argument("--fps", type=int, default=20)
    args = ap.parse_args()
    frames = sorted(glob.glob(os.path.join(args.run, "frames", "*.vtp")))
    if not frames:
        print(f"no frames in {args.run}/frames", file=sys.stderr)
        return 1
    if shutil.which("ffmpeg") is None:
        print("ffmpeg not found (apt-get install ffmpeg)", file=sys.stderr)
        return 1
    times = timestamps(args.run)
    data = [read_vtp(f) for f in frames]
    allp = np.vstack([d[0] for d in data])
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    centre, half = (lo + hi) / 2, max((hi - lo).max() / 2, 1e-6)
    vmax = max((np.abs(d[2].get(args.field, np.zeros(1))).max() for d in data), default=1.0) or 1.0
    tmp = tempfile.mkdtemp(prefix="idp_video_")
    cmap = plt.get_cmap("plasma")
    light = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    for i, (f, (pts, tris, cells)) in enumerate(zip(frames, data)):
        fig = plt.figure(figsize=(6.4, 4.8), dpi=100)
        ax = fig.add_subplot(111, projection="3d")
        tri_pts = pts[tris]
        normals = np.cross(tri_pts[:, 1] - tri_pts[:, 0], tri_pts[:, 2] - tri_pts[:, 0])
        norm = np.linalg.norm(normals, axis=1, keepdims=True)
        shade = 0.6 + 0.4 * np.abs((normals / np.maximum(norm, 1e-30)) @ light)
        values = cells.get(args.field, np.zeros(len(tris)))
        colors = cmap(np.clip(values / vmax, 0, 1))
        colors[:, :3] *= shade[:, None]
        ax.add_collection3d(Poly3DCollection(tri_pts, facecolors=colors, edgecolors=(0, 0, 0, 0.15), linewidths=0.2))
        for k, setter in enumerate((ax.set_xlim, ax.set_ylim, ax.set_zlim)):
            setter(centre[k] - half, centre[k] + half)
        ax.set_box_aspect((1, 1, 1))
        ax.view_init(elev=20, azim=-60 + 0.2 * i)
        t = times.get(os.path.basename(f), float(i))
        ax.set_title(f"t = {t:.4f} s   colour: {args.field} (max {vmax:.3g})")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        fig.savefig(os.path.join(tmp, f"f{i:05d}.png"))
        plt.close(fig)
    out = os.path.join(args.run, "deployment.avi")
    subprocess.run(["ffmpeg", "-y", "-loglevel", "error", "-framerate", str(args.fps), "-i", os.path.join(tmp, "f%05d.png"),
                    "-c:v", "mpeg4", "-q:v", "3", "-pix_fmt", "yuv420p", out], check=True)
    shutil.rmtree(tmp)
    print(f"  {out} ({len(frames)} frames)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
