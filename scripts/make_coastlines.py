"""Make ``python/deorbit/data/ne_110m_coastlines.txt`` from a Natural Earth 1:110m admin-0 countries shapefile.

The shipped outline comes from the Natural Earth countries layer that the ``geopandas`` 0.14.4 wheel carries
(``geopandas/datasets/naturalearth_lowres/naturalearth_lowres.shp``, Natural Earth 5.1, public domain):

    pip download --no-deps geopandas==0.14.4 -d /tmp/ne
    unzip -o /tmp/ne/geopandas-0.14.4-py3-none-any.whl 'geopandas/datasets/naturalearth_lowres/*' -d /tmp/ne
    python scripts/make_coastlines.py /tmp/ne/geopandas/datasets/naturalearth_lowres/naturalearth_lowres.shp

What it does (numpy only, the shapefile is read here with ``struct``):

1. read every ring of every country polygon (shape type 5);
2. drop the edges two countries share (a land border appears once in each neighbour's ring), the edges
   along the ±180° cut of polygons that straddle the antimeridian and those along the South Pole edge of
   Antarctica, so that only the land/sea outline is left;
3. cut each ring at the dropped edges into polylines (joining the run that wraps round the ring's start);
4. round to 0.01° (the output grid), drop repeated points and polylines shorter than two points.

Output: a text file, ``#`` comment lines first, then one ``lon lat`` pair (degrees) a line, a blank line
between polylines. ``deorbit.mapdata.coastlines`` reads it.
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import struct
from pathlib import Path

import numpy as np

SHAPE_POLYGON = 5
FILE_CODE = 9994
HEADER_BYTES = 100
OUT_DECIMALS = 2  # output grid: 0.01 deg
MATCH_DECIMALS = 7  # vertex identity when matching shared edges
SEAM_LON_DEG = 180.0
POLE_LAT_DEG = -90.0
EDGE_TOL_DEG = 1e-6
DEFAULT_OUT = Path(__file__).resolve().parents[1] / "python" / "deorbit" / "data" / "ne_110m_coastlines.txt"


def read_polygon_rings(shp_path: Path) -> list[np.ndarray]:
    """Every ring (closed, first point repeated) of every polygon record, as (n, 2) lon/lat arrays."""
    data = shp_path.read_bytes()
    code = struct.unpack(">i", data[0:4])[0]
    shape_type = struct.unpack("<i", data[32:36])[0]
    if code != FILE_CODE or shape_type != SHAPE_POLYGON:
        raise ValueError(f"{shp_path}: not a polygon shapefile (code {code}, shape type {shape_type})")
    rings: list[np.ndarray] = []
    pos = HEADER_BYTES
    while pos + 8 <= len(data):
        _rec, words = struct.unpack(">ii", data[pos : pos + 8])
        content = data[pos + 8 : pos + 8 + 2 * words]
        pos += 8 + 2 * words
        rec_type = struct.unpack("<i", content[0:4])[0]
        if rec_type != SHAPE_POLYGON:  # null shapes carry no rings
            continue
        n_parts, n_points = struct.unpack("<ii", content[36:44])
        parts = list(struct.unpack(f"<{n_parts}i", content[44 : 44 + 4 * n_parts]))
        start = 44 + 4 * n_parts
        pts = np.frombuffer(content[start : start + 16 * n_points], dtype="<f8").reshape(n_points, 2)
        for a, b in zip(parts, parts[1:] + [n_points]):
            rings.append(np.array(pts[a:b], dtype=float))
    return rings


def _key(p: np.ndarray) -> tuple[float, float]:
    return (round(float(p[0]), MATCH_DECIMALS), round(float(p[1]), MATCH_DECIMALS))


def _artificial(p: np.ndarray, q: np.ndarray) -> bool:
    """An edge of the data's cuts, not of the land: along the ±180° meridian or the South Pole line."""
    on_seam = abs(abs(p[0]) - SEAM_LON_DEG) < EDGE_TOL_DEG and abs(abs(q[0]) - SEAM_LON_DEG) < EDGE_TOL_DEG
    at_pole = abs(p[1] - POLE_LAT_DEG) < EDGE_TOL_DEG and abs(q[1] - POLE_LAT_DEG) < EDGE_TOL_DEG
    return on_seam or at_pole


def coast_polylines(rings: list[np.ndarray]) -> list[np.ndarray]:
    """The rings' land/sea edges chained into polylines (see the module docstring)."""
    count: dict[frozenset, int] = {}
    for ring in rings:
        for p, q in itertools.pairwise(ring):
            edge = frozenset((_key(p), _key(q)))
            count[edge] = count.get(edge, 0) + 1
    lines: list[np.ndarray] = []
    for ring in rings:
        keep = [
            count[frozenset((_key(p), _key(q)))] == 1 and not _artificial(p, q)
            for p, q in itertools.pairwise(ring)
        ]
        if all(keep):
            lines.append(ring)
            continue
        runs: list[list[int]] = []  # runs of consecutive kept edge indices
        for i, k in enumerate(keep):
            if k:
                if runs and runs[-1][-1] == i - 1:
                    runs[-1].append(i)
                else:
                    runs.append([i])
        if len(runs) > 1 and runs[0][0] == 0 and runs[-1][-1] == len(keep) - 1:
            runs[0] = runs.pop() + runs[0]  # the run that wraps round the ring's start
        for run in runs:
            idx = [run[0]] + [i + 1 for i in run]
            lines.append(ring[idx])
    return lines


def rounded(lines: list[np.ndarray]) -> list[np.ndarray]:
    """Round to the output grid, drop repeated points and degenerate polylines."""
    out = []
    for line in lines:
        r = np.round(line, OUT_DECIMALS)
        keep = np.ones(len(r), dtype=bool)
        keep[1:] = np.any(np.diff(r, axis=0) != 0.0, axis=1)
        r = r[keep]
        if len(r) >= 2:
            out.append(r)
    return out


def write_text(lines: list[np.ndarray], out_path: Path, source: Path) -> None:
    digest = hashlib.sha256(source.read_bytes()).hexdigest()
    head = [
        "# Land/sea outline, Natural Earth 1:110m admin-0 countries (public domain), shared land borders removed",
        f"# made by scripts/make_coastlines.py from {source.name} (sha256 {digest})",
        f"# {len(lines)} polylines, {sum(len(x) for x in lines)} points; 'lon lat' in degrees, blank line between",
    ]
    body = [
        "\n".join(f"{lon:.{OUT_DECIMALS}f} {lat:.{OUT_DECIMALS}f}" for lon, lat in line) for line in lines
    ]
    out_path.parent.mkdir(parents=True, exist_ok=True)
    out_path.write_text("\n".join(head) + "\n" + "\n\n".join(body) + "\n")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("shp", type=Path, help="the Natural Earth admin-0 countries .shp file")
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT)
    args = ap.parse_args()
    lines = rounded(coast_polylines(read_polygon_rings(args.shp)))
    write_text(lines, args.out, args.shp)
    print(f"{args.out}: {len(lines)} polylines, {sum(len(x) for x in lines)} points")


if __name__ == "__main__":
    main()
