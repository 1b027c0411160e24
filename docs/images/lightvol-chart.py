#!/usr/bin/env python3
"""Error-vs-time charts of lightvol, slices, dos and mdos over all their
settings (docs/methods/lightvol.md, mdos.md). obscura-eval draws one chart
per scene file; the lightvol resolutions, chroma subsampling, the eye pass
and the dos/mdos tap merging are separate scene files (a scene holds one
parameter set per method), so this merges their results.csv rows by base
scene into one SVG each:

  obscura-eval --quick --out OUT --scenes tests/scenes/lightvol-sweep*.json ...
  python3 docs/images/lightvol-chart.py OUT/results.csv docs/images

Points: GPU frame time (log scale) against RMSE to reference-light; label
method[variant] with the variant the scene file's suffix."""
import csv
import math
import sys
from collections import defaultdict

BASES = ["lightvol-sweep", "lightvol-tilt", "lightvol-chest-ct", "lightvol-mri-head"]
COLOURS = {"emission-absorption": "#888888", "phong": "#1f77b4", "lightvol": "#d62728",
           "slices": "#7f7f7f", "dos": "#2ca02c", "mdos": "#9467bd"}


def base_and_variant(scene):
    for base in sorted(BASES, key=len, reverse=True):
        if scene == base:
            return base, ""
        if scene.startswith(base + "-"):
            return base, scene[len(base) + 1:]
    return None, None


def chart(base, points):
    w, h, left, right, top, bottom = 640, 420, 70, 170, 40, 50
    xs = [math.log10(p[0]) for p in points]
    ys = [p[1] for p in points]
    x0, x1 = math.floor(min(xs)), math.ceil(max(xs))
    y1 = max(ys) * 1.1
    def px(x): return left + (math.log10(x) - x0) / max(x1 - x0, 1e-9) * (w - left - right)
    def py(y): return h - bottom - y / y1 * (h - top - bottom)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" '
           f'font-family="sans-serif" font-size="11">',
           f'<rect width="{w}" height="{h}" fill="white"/>',
           f'<text x="{left}" y="20" font-size="14">{base}: RMSE vs GPU frame time '
           f'(reference-light, llvmpipe)</text>',
           f'<line x1="{left}" y1="{h-bottom}" x2="{w-right}" y2="{h-bottom}" stroke="black"/>',
           f'<line x1="{left}" y1="{top}" x2="{left}" y2="{h-bottom}" stroke="black"/>']
    for e in range(x0, x1 + 1):
        x = px(10 ** e)
        out.append(f'<line x1="{x}" y1="{h-bottom}" x2="{x}" y2="{h-bottom+4}" stroke="black"/>'
                   f'<text x="{x}" y="{h-bottom+16}" text-anchor="middle">{10**e:g}</text>')
    for i in range(6):
        y = y1 * i / 5
        out.append(f'<text x="{left-6}" y="{py(y)+4}" text-anchor="end">{y:.3f}</text>'
                   f'<line x1="{left}" y1="{py(y)}" x2="{w-right}" y2="{py(y)}" stroke="#eee"/>')
    out.append(f'<text x="{(left+w-right)/2}" y="{h-12}" text-anchor="middle">'
               f'GPU frame time (ms, log)</text>')
    out.append(f'<text x="16" y="{(top+h-bottom)/2}" transform="rotate(-90 16 {(top+h-bottom)/2})"'
               f' text-anchor="middle">RMSE</text>')
    for ms, rmse, method, label in sorted(points):
        c = COLOURS.get(method, "black")
        out.append(f'<circle cx="{px(ms):.1f}" cy="{py(rmse):.1f}" r="4" fill="{c}"/>'
                   f'<text x="{px(ms)+6:.1f}" y="{py(rmse)-4:.1f}" fill="{c}">{label}</text>')
    legend_y = top
    for method, c in COLOURS.items():
        out.append(f'<circle cx="{w-right+20}" cy="{legend_y}" r="4" fill="{c}"/>'
                   f'<text x="{w-right+28}" y="{legend_y+4}">{method}</text>')
        legend_y += 16
    out.append('</svg>')
    return "\n".join(out) + "\n"


def main():
    *inputs, outdir = sys.argv[1:]
    groups = defaultdict(list)
    for path in inputs:
        for row in csv.DictReader(open(path)):
            if row["status"] != "ok":
                continue
            base, variant = base_and_variant(row["scene"])
            if base is None:
                continue
            label = row["method"] + (f"[{variant}]" if variant else "")
            groups[base].append((float(row["gpu_ms"]), float(row["rmse"]), row["method"], label))
    for base, points in groups.items():
        path = f"{outdir}/{base}-error-vs-time.svg"
        open(path, "w").write(chart(base, points))
        print("wrote", path)


if __name__ == "__main__":
    main()
