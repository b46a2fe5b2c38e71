"""`coto bench` end to end on a tiny workload: cells, resume, metrics, report, compare, ablations."""

from __future__ import annotations

import json

import pytest
import trimesh

from cotograsp_sdk.grasp_file import read_grasp_file
from helpers import run_cli


@pytest.fixture(scope="module")
def objs(tmp_path_factory):
    d = tmp_path_factory.mktemp("bench-objs")
    trimesh.creation.icosphere(subdivisions=3, radius=0.03).export(d / "ball.stl")
    (d / "broken.obj").write_text("# no faces\n")
    return d


def test_bench_runs_resumes_reports_and_compares(capsys, objs, tmp_path):
    out = tmp_path / "run"
    args = ["bench", "--hand", "allegro", "--objects", str(objs), "--topologies", "M3", "--per", "1",
            "--protocol", "cotograsp", "--out", str(out), "--workers", "1"]
    code, stdout, err = run_cli(capsys, *args)
    assert code == 0, err
    res = json.loads((out / "results.json").read_text())
    assert res["schema"] == "cotograsp-bench-results/2" and res["cells"] == 2 and res["per"] == 1
    s = res["summary"]["allegro"]
    assert s["objects_failed"] == ["broken"]  # recorded and skipped
    for key in ("SR_per_topology_avg", "TC", "H_SR", "H_TC", "coverage_after_filter", "SR_per_group", "SR_per_object"):
        assert key in s["cotograsp"], key
    assert 0.0 <= s["cotograsp"]["SR_all_attempts"] <= 1.0
    assert set(s["stage_seconds_per_grasp"]) == {"pose_sampling", "network", "label_check", "force_closure", "optimisation",
                                                "recognition", "closing_check"}
    assert s["stage_seconds_per_grasp"]["closing_check"] > 0 and 0 <= s["closing_check_pass_rate"] <= 1  # on by default
    assert 0 <= s["final_check_pass_rate"] <= 1
    for cell in (out / "units").glob("allegro/*/*.json"):  # work spent on a failed search still counts
        syn = json.loads(cell.read_text()).get("synthesis", {})
        if (syn.get("error") or "").startswith("no "):
            assert syn["stats"]["label_checks"] > 0 and "timings_s" in syn["stats"]
    report = (out / "report.md").read_text()
    assert "| allegro | cotograsp |" in report and (out / "allegro_sr_tc.png").is_file()
    # The failure funnel: every attempt of the loaded objects ends somewhere, once.
    funnel = s["cotograsp"]["funnel"]
    assert sum(funnel.values()) == s["attempts"] == 1 and all(k == "held" or ":" in k for k in funnel)
    assert sum(sum(v.values()) for v in s["cotograsp"]["funnel_per_topology"].values()) == 1
    assert "where attempts ended" in report and (out / "allegro_funnel_cotograsp.png").is_file()
    html = (out / "report.html").read_text()
    assert "<table>" in html and "allegro_sr_tc.png" in html  # the same tables and plots as report.md
    for picture in (out / "gallery").glob("*.png"):  # each gallery grasp: a picture, a file coto view opens, a link
        hand, topology, outcome = picture.stem.split("_")
        assert hand == "allegro" and topology == "M3" and outcome in ("held", "failed")
        assert read_grasp_file(picture.with_suffix(".json")).grasps and picture.name in html and "coto view" in html
    code, _, err = run_cli(capsys, *args)
    assert code == 1 and "add --resume" in err
    code, stdout, _ = run_cli(capsys, *args, "--resume")
    assert code == 0 and json.loads((out / "results.json").read_text())["cells_run_now"] == 0
    out2 = tmp_path / "no-network"
    code, _, err = run_cli(capsys, *[a if a != str(out) else str(out2) for a in args], "--ablation", "no-network")
    assert code == 0, err
    code, stdout, _ = run_cli(capsys, "bench", "--compare", str(out), str(out2))
    assert code == 0 and "allegro/cotograsp/SR_per_topology_avg" in stdout


def test_bench_bad_input(capsys, tmp_path):
    code, _, err = run_cli(capsys, "bench", "--hand", "allegro")
    assert code == 1 and "--out DIR is required" in err
    with pytest.raises(SystemExit) as exit_info:  # a usage error: argparse exits 2
        run_cli(capsys, "bench", "--hand", "allegro", "--protocol", "gentle", "--out", str(tmp_path))
    assert exit_info.value.code == 2 and "unknown protocol 'gentle'; valid: cotograsp, strict" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_info:  # the ablation renamed when the closing check became the default
        run_cli(capsys, "bench", "--hand", "allegro", "--ablation", "closing-check", "--out", str(tmp_path))
    err = capsys.readouterr().err
    assert exit_info.value.code == 2 and "invalid choice: 'closing-check'" in err and "'no-closing-check'" in err
    code, _, err = run_cli(capsys, "bench", "--hand", "nohand", "--out", str(tmp_path))
    assert code == 1 and "unknown hand 'nohand'" in err
    code, _, err = run_cli(capsys, "bench", "--compare", str(tmp_path), str(tmp_path))
    assert code == 1 and "no results.json there" in err


def test_bench_weights_are_checked_before_any_cell_runs(capsys, tmp_path):
    from cotograsp_sdk.hand import load_hand

    out = tmp_path / "run"
    code, _, err = run_cli(capsys, "bench", "--hand", "allegro,shadow", "--weights", "my.safetensors", "--out", str(out))
    assert code == 1 and "--weights my.safetensors: a checkpoint is for one hand; name it alone in --hand" in err
    code, _, err = run_cli(capsys, "bench", "--hand", "allegro", "--weights", str(tmp_path / "none.safetensors"),
                           "--out", str(out))
    assert code == 1 and f"no checkpoint at {tmp_path / 'none.safetensors'}" in err
    shadow_weights = load_hand("shadow").embodiment.checkpoint_path
    code, _, err = run_cli(capsys, "bench", "--hand", "allegro", "--weights", str(shadow_weights), "--out", str(out))
    assert code == 1 and "was trained for hand 'shadow'" in err and "not 'allegro'" in err
    assert not out.exists()  # refused before the run folder was made
