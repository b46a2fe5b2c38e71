"""`coto view`: the viewer's scene and controls in-process, then the real thing in headless
Chromium (skipped, with the reason, where no browser is installed; .ci/run installs one)."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

from cotograsp_sdk.hand import load_hand
from cotograsp_sdk.viewer.grasp_view import GraspFileView, grasp_table
from helpers import run_cli
from posed_grasps import write_posed_grasp_file

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
#: Chromium flags for a headless run on a machine with no GPU and no network: software WebGL,
#: and none of the background connections that a closed network refuses.
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def posed(tmp_path_factory):
    hand = load_hand("allegro")
    return hand, *write_posed_grasp_file(tmp_path_factory.mktemp("view"), hand, "M4", copies=3)


def test_grasp_view_controls(posed):
    import viser

    hand, path, q, T, _ = posed
    server = viser.ViserServer(host="127.0.0.1", port=_free_port(), verbose=False)
    try:
        view = GraspFileView(server, path, "cotograsp")
        assert grasp_table(view.file).count("\n") == 2 + 3 - 1  # header, rule, three rows
        points, zone = view.contacts(0)
        assert len(points) > 0 and {10, 11, 22} <= set(zone.tolist())
        view.motion.value = 0.0  # pre-grasp: the object at the approach pose, the hand open
        view.show_motion()
        assert np.allclose(view.object.position, T[:3, 3] + 0.05 * np.asarray(hand.spec.palm_direction), atol=1e-6)
        view.motion.value = 1.0
        view.show_motion()
        assert np.allclose(view.object.position, T[:3, 3], atol=1e-6)
        view._simulate(0)  # what selecting a grasp starts in the background with --sim
        frames, outcome = view._traces[0]
        assert outcome.success and len(frames) > 100 and view.sim_time.max == len(frames) - 1
        view.sim_time.value = len(frames) - 1
        view.show_frame()
        assert "outcome: held" in view.sim_readout.content
    finally:
        server.stop()


def test_view_bad_input(capsys, posed, tmp_path):
    code, _, err = run_cli(capsys, "view")
    assert code == 1 and "give a grasp file or --hand NAME" in err
    code, _, err = run_cli(capsys, "view", str(tmp_path / "none.json"))
    assert code == 1 and "not found" in err
    code, _, err = run_cli(capsys, "view", "--hand", "allegro", "--sim")
    assert code == 1 and "--sim replays a grasp" in err
    code, _, err = run_cli(capsys, "view", str(posed[1]), "--port", "70000")
    assert code == 1 and "--port 70000" in err
    code, _, err = run_cli(capsys, "view", str(posed[1]), "--stop-after", "-1")
    assert code == 1 and "--stop-after -1.0: use a positive number of seconds" in err
    code, _, err = run_cli(capsys, "view", str(posed[1]), "--hand", "allegro")
    assert code == 1 and "one of them" in err


def _start(args: list[str]) -> tuple[subprocess.Popen, str]:
    """`coto view ARGS` in a subprocess; returns it and the URL it printed."""
    proc = subprocess.Popen([sys.executable, "-m", "cotograsp_cli.main", "view", *args, "--stop-after", "240"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=dict(os.environ))
    deadline = time.monotonic() + 120
    for line in proc.stdout:
        if line.startswith("coto view: http://"):
            return proc, line.split()[2]
        if time.monotonic() > deadline:
            break
    proc.kill()
    raise AssertionError("coto view printed no URL")


@pytest.mark.skipif(CHROMIUM is None, reason="no Chromium on this machine (.ci/run installs Debian's chromium)")
@pytest.mark.parametrize("what", ["grasps", "hand"])
def test_viewer_in_a_real_browser(posed, tmp_path, what):
    pytest.importorskip("playwright", reason="playwright (the dev extra) drives the browser")
    from PIL import Image
    from playwright.sync_api import sync_playwright

    _, path, *_ = posed
    port = _free_port()
    args = [str(path), "--sim", "--protocol", "strict"] if what == "grasps" else ["--hand", "allegro"]
    proc, url = _start([*args, "--port", str(port)])
    assert url == f"http://127.0.0.1:{port}"  # bound to this machine only
    shot = tmp_path / "viewer.png"
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
            page = browser.new_page(viewport={"width": 1100, "height": 700})
            page.goto(url)
            page.wait_for_selector("canvas", timeout=60_000)
            expected = "3 grasps" if what == "grasps" else "allegro: 16 joints"
            page.wait_for_function(f"document.body.innerText.includes({expected!r})", timeout=60_000)
            page.wait_for_timeout(3000)  # the meshes stream in after the page
            text = page.inner_text("body")
            box = page.locator("canvas").first.bounding_box()
            page.screenshot(path=str(shot))
            browser.close()
    finally:
        proc.terminate()
        proc.wait(timeout=30)
    if what == "grasps":
        rows = [line for line in text.splitlines() if "\t" in line and line.split("\t")[0].strip().isdigit()]
        assert len(rows) == 3, text  # the grasp list: one row per grasp of the file
    img = np.asarray(Image.open(shot).convert("RGB"))
    # The 3-D view (left of the control panel) is not blank: the hand's and object's shaded
    # pixels differ from the white background.
    scene = img[int(box["y"]):int(box["y"] + box["height"]), int(box["x"]):int(box["x"] + box["width"] * 0.6)]
    drawn = (np.abs(scene.astype(int) - 255).sum(-1) > 60).mean()
    assert drawn > 0.01, f"canvas looks blank ({drawn:.4f} of its pixels drawn)"
    if os.environ.get("COTO_KEEP_SCREENSHOT"):
        shutil.copy(shot, os.environ["COTO_KEEP_SCREENSHOT"] + f"_{what}.png")
