"""Render and viewer timings: pictures per hand, and `coto view` start-up.

    .venv/bin/python benchmarks/bench_render.py [--out benchmarks/results/render.json]

Per hand, on the posed test grasp (tests/posed_grasps.py, a tripod on a ball) and the hand
alone: building the zone patches (once per hand per process), the grasp scene (contacts), one
480x480 view, a four-view sheet and a 36-frame 320x320 turntable. Then `coto view` on that
grasp file: seconds until it prints its URL, and (where Chromium and playwright exist) until a
headless browser shows the grasp list. Every figure is the median of REPEATS runs.
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPEATS = 3
ROOT = Path(__file__).resolve().parent.parent


def _median_s(fn, repeats: int = REPEATS) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return round(statistics.median(times), 3)


def picture_rows(folder: Path) -> list[dict]:
    sys.path.insert(0, str(ROOT / "tests"))
    from posed_grasps import write_posed_grasp_file

    from cotograsp_sdk.grasp_file import read_grasp_file
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.objects.geometry import ObjectGeometry
    from cotograsp_sdk.objects.loading import load_object
    from cotograsp_sdk.render import scene as scene_module
    from cotograsp_sdk.render.scene import grasp_scene, hand_scene
    from cotograsp_sdk.render.sheet import save_sheet, save_turntable
    from cotograsp_sdk.render.tiny import View, render_views

    rows = []
    for name, case in (("allegro", "M4"), ("shadow", "M3")):
        hand = load_hand(name)
        path, *_ = write_posed_grasp_file(folder / name, hand, case, copies=1)
        record = read_grasp_file(path, hand).grasps[0]
        obj = load_object(path.parent / "ball.stl")
        geo = ObjectGeometry(obj)
        t0 = time.perf_counter()
        scene_module.zone_patches(hand)
        patches_s = time.perf_counter() - t0
        scene = grasp_scene(hand, obj, record, geo)
        alone = hand_scene(hand, hand.model.pose("straight").numpy())
        rows.append({
            "hand": name, "triangles": sum(len(m.faces) for m in scene.meshes),
            "zone_patches_once_s": round(patches_s, 3),
            "grasp_scene_s": _median_s(lambda: grasp_scene(hand, obj, record, geo)),
            "one_view_480_s": _median_s(lambda: render_views(scene, [View(20.0)], 480, 480)),
            "grasp_sheet_4_views_s": _median_s(lambda: save_sheet(folder / f"{name}_grasp.png", scene)),
            "hand_sheet_4_views_s": _median_s(lambda: save_sheet(folder / f"{name}_hand.png", alone)),
            "turntable_36_frames_320_s": _median_s(lambda: save_turntable(folder / f"{name}.gif", scene), repeats=1),
        })
        print(rows[-1], flush=True)
    return rows


def viewer_rows(folder: Path) -> list[dict]:
    grasp_file = folder / "allegro" / "posed.json"
    chromium = shutil.which("chromium")
    rows = []
    for k in range(REPEATS):
        port = 8700 + k
        t0 = time.perf_counter()
        proc = subprocess.Popen([sys.executable, "-m", "cotograsp_cli.main", "view", str(grasp_file), "--port", str(port),
                                 "--stop-after", "120"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        row = {}
        try:
            for line in proc.stdout:
                if line.startswith("coto view: http://"):
                    row["url_printed_s"] = round(time.perf_counter() - t0, 2)
                    break
            if chromium:
                try:
                    from playwright.sync_api import sync_playwright
                except ImportError:
                    sync_playwright = None
                if sync_playwright:
                    with sync_playwright() as pw:
                        browser = pw.chromium.launch(executable_path=chromium, args=[
                            "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
                            "--disable-background-networking", "--disable-component-update", "--disable-sync"])
                        page = browser.new_page()
                        t1 = time.perf_counter()
                        page.goto(f"http://127.0.0.1:{port}")
                        page.wait_for_function("document.body.innerText.includes('grasps of')", timeout=60_000)
                        row["page_shows_grasp_list_s"] = round(time.perf_counter() - t1, 2)
                        browser.close()
        finally:
            proc.terminate()
            proc.wait(timeout=30)
        rows.append(row)
        print(row, flush=True)
    keys = sorted({k for r in rows for k in r})
    return [{"median_" + k: statistics.median(r[k] for r in rows if k in r) for k in keys}]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "benchmarks/results/render.json"))
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        result = {"benchmark": "render", "machine": f"{platform.platform()}, {os.cpu_count()} cores",
                  "commit": subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                                           cwd=ROOT).stdout.strip(),
                  "pictures": picture_rows(folder), "viewer": viewer_rows(folder)}
    from cotograsp_sdk.io import atomic_write_json

    atomic_write_json(args.out, result)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
