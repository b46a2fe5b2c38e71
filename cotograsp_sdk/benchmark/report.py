"""Benchmark metrics (method.md section 7) from the cell records, the results.json and the
Markdown report with its plots."""

from __future__ import annotations

import math
from collections import defaultdict
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from cotograsp_sdk.io import atomic_write_text
from cotograsp_sdk.topology.metrics import normalised_entropy
from cotograsp_sdk.topology.templates import default_templates

#: Convexity bands of the "SR retained" metric.
CONVEX_MIN, NONCONVEX_MAX = 0.9, 0.4
#: Synthesis stages timed per grasp (simulation excluded); "recognition" includes the final check.
STAGES = ("pose_sampling", "network", "label_check", "force_closure", "optimisation", "recognition")


def _held(g: dict, proto: str) -> bool:
    return bool(g.get("simulation", {}).get(proto, {}).get("success"))


def _correct(g: dict) -> bool:
    rec = g["recognition"]
    return g["requested_topology"] in (rec.get("tied") or [])


def summarise(cells: list[dict], protocols: list[str]) -> dict:
    groups = {t.id: t.group for t in default_templates()}
    by_hand: dict[str, list[dict]] = defaultdict(list)
    for c in cells:
        by_hand[c["spec"]["hand"]].append(c)
    out = {}
    for hand, hc in by_hand.items():
        failed_objects = sorted({c["spec"]["object_name"] for c in hc if c["status"] == "object_failed"})
        ok = [c for c in hc if c["status"] == "done"]
        topologies = sorted({c["spec"]["topology"] for c in ok}, key=lambda t: int(t[1:]))
        res = {"cells": len(hc), "cells_failed": sum(c["status"] == "failed" for c in hc), "objects_failed": failed_objects,
               "objects": len({c["spec"]["object_name"] for c in ok}), "topologies": len(topologies)}
        syn = defaultdict(float)
        stage = defaultdict(float)
        found = 0
        for c in ok:
            s = c.get("synthesis", {})
            for k in ("label_checks", "label_passed", "fc_checks", "fc_passed", "final_checks", "final_passed"):
                syn[k] += s.get(k, 0)
            for k, v in s.get("timings_s", {}).items():
                stage[k] += v
            found += s.get("found", 0)
        res["label_check_pass_rate"] = syn["label_passed"] / max(1, syn["label_checks"])
        res["force_closure_pass_rate"] = syn["fc_passed"] / max(1, syn["fc_checks"])
        res["final_check_pass_rate"] = syn["final_passed"] / max(1, syn["final_checks"])
        res["grasps_found"] = found
        res["attempts"] = sum(c["spec"]["per"] for c in ok)
        res["seconds_per_grasp"] = sum(stage[k] for k in STAGES) / max(1, found)
        res["stage_seconds_per_grasp"] = {k: stage[k] / max(1, found) for k in STAGES}
        grasps = [g for c in ok for g in c["grasps"]]
        res["pre_physics_tc_of_found"] = float(np.mean([_correct(g) for g in grasps])) if grasps else 0.0
        res["max_penetration_mm_mean"] = float(np.mean([g["max_penetration_mm"] for g in grasps])) if grasps else None
        for proto in protocols:
            res[proto] = _protocol_metrics(ok, topologies, groups, proto)
        res["confusion"] = _confusion(ok)
        res["diversity"] = _diversity(grasps)
        out[hand] = res
    return out


def _protocol_metrics(cells, topologies, groups, proto) -> dict:
    # Per (object, topology) pair: successes / attempts (attempts = requested grasps).
    pair = {}
    for c in cells:
        n = c["spec"]["per"]
        held = [g for g in c["grasps"] if _held(g, proto)]
        pair[(c["spec"]["object_name"], c["spec"]["topology"])] = {
            "sr": len(held) / n, "tc": sum(_correct(g) for g in held) / n,
            "convexity": c.get("object", {}).get("convexity")}
    compatible = {k: v for k, v in pair.items() if v["sr"] > 0}  # the 0 %-SR compatibility filter
    per_topo_sr, per_topo_tc = {}, {}
    for t in topologies:
        vals = [v for (o, tt), v in compatible.items() if tt == t]
        allv = [v for (o, tt), v in pair.items() if tt == t]
        per_topo_sr[t] = float(np.mean([v["sr"] for v in vals])) if vals else 0.0
        per_topo_tc[t] = float(np.mean([v["tc"] for v in allv])) if allv else 0.0
    per_group = defaultdict(list)
    for t, v in per_topo_sr.items():
        per_group[groups.get(t, "?")].append(v)
    per_object = defaultdict(list)
    for (o, t), v in pair.items():
        per_object[o].append(v["sr"])
    convex = [v["sr"] for v in pair.values() if v["convexity"] is not None and v["convexity"] > CONVEX_MIN]
    nonconvex = [v["sr"] for v in pair.values() if v["convexity"] is not None and v["convexity"] < NONCONVEX_MAX]
    sr_convex = float(np.mean(convex)) if convex else None
    sr_nonconvex = float(np.mean(nonconvex)) if nonconvex else None
    M = len(topologies)
    return {
        "SR_per_topology_avg": float(np.mean(list(per_topo_sr.values()))) if per_topo_sr else 0.0,
        "SR_all_attempts": float(np.mean([v["sr"] for v in pair.values()])) if pair else 0.0,
        "TC": float(np.mean(list(per_topo_tc.values()))) if per_topo_tc else 0.0,
        "H_SR": normalised_entropy(per_topo_sr, M), "H_TC": normalised_entropy(per_topo_tc, M),
        "coverage_after_filter": len(compatible) / max(1, len(pair)),
        "SR_per_topology": per_topo_sr, "TC_per_topology": per_topo_tc,
        "SR_per_group": {g: float(np.mean(v)) for g, v in per_group.items()},
        "SR_per_object": {o: float(np.mean(v)) for o, v in per_object.items()},
        "SR_convex": sr_convex, "SR_nonconvex": sr_nonconvex,
        "SR_retained_convex_to_nonconvex": (sr_nonconvex / sr_convex) if sr_convex and sr_nonconvex is not None else None,
    }


def _confusion(cells) -> dict:
    table: dict = defaultdict(lambda: defaultdict(float))
    for c in cells:
        for g in c["grasps"]:
            labels = g["recognition"].get("tied") or [g["recognition"]["label"]]
            for lab in labels:
                table[g["requested_topology"]][lab] += 1 / len(labels)
    return {k: dict(v) for k, v in table.items()}


def _diversity(grasps) -> dict:
    if len(grasps) < 2:
        return {"t_std_m": None, "R_std_rad": None, "Q_std_rad": None}
    T = np.array([g["T_palm_object"] for g in grasps])
    rotvec = Rotation.from_matrix(T[:, :3, :3]).as_rotvec()
    Q = np.array([list(g["joints"].values()) for g in grasps])
    return {"t_std_m": float(T[:, :3, 3].std(0).mean()), "R_std_rad": float(rotvec.std(0).mean()),
            "Q_std_rad": float(Q.std(0).mean())}


def write_report(out: Path, summary: dict, meta: dict, protocols: list[str], cells: list[dict]) -> Path:
    from cotograsp_sdk.viz import plt, save_figure

    lines = [f"# CoToGrasp benchmark: {meta['objects_spec']}", "",
             f"hands {', '.join(summary)}; {meta['per']} grasps per object and topology; protocols {', '.join(protocols)}; "
             f"ablation `{meta['ablation']}`; seed {meta['seed']}; commit {meta['commit']}; machine {meta['machine']}", ""]
    lines += ["| hand | protocol | SR % (per-topology avg) | SR % (all attempts) | TC % | H_SR | H_TC | coverage | label-check pass | force-closure pass | final-check pass | s/grasp |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for hand, r in summary.items():
        for p in protocols:
            m = r[p]
            lines.append(f"| {hand} | {p} | {100 * m['SR_per_topology_avg']:.2f} | {100 * m['SR_all_attempts']:.2f} | {100 * m['TC']:.2f} | "
                         f"{m['H_SR']:.2f} | {m['H_TC']:.2f} | {m['coverage_after_filter']:.2f} | {r['label_check_pass_rate']:.2f} | "
                         f"{r['force_closure_pass_rate']:.2f} | {r.get('final_check_pass_rate', float('nan')):.2f} | "
                         f"{r['seconds_per_grasp']:.2f} |")
    lines.append("")
    for hand, r in summary.items():
        st = r["stage_seconds_per_grasp"]
        lines.append(f"**{hand}** time per grasp by stage (s): " + ", ".join(f"{k} {v:.3f}" for k, v in st.items()))
        lines.append(f"diversity: {r['diversity']}; objects that failed to load: {r['objects_failed'] or 'none'}")
        lines.append("")
        p0 = protocols[0]
        m = r[p0]
        topo = list(m["SR_per_topology"])
        fig, ax = plt.subplots(figsize=(max(6, len(topo) * 0.45), 3.4))
        x = np.arange(len(topo))
        ax.bar(x - 0.2, [100 * m["SR_per_topology"][t] for t in topo], 0.4, label="SR")
        ax.bar(x + 0.2, [100 * m["TC_per_topology"][t] for t in topo], 0.4, label="TC")
        ax.set_xticks(x, topo, rotation=90)
        ax.set_ylabel("%")
        ax.legend()
        ax.set_title(f"{hand}: SR and TC per topology ({p0})")
        fig.tight_layout()
        save_figure(fig, out / f"{hand}_sr_tc.png")
        conf = r["confusion"]
        labels = sorted({k for v in conf.values() for k in v} | set(conf), key=lambda s: (not s.startswith("M"), int(s[1:]) if s.startswith("M") else 0, s))
        fig, ax = plt.subplots(figsize=(max(6, len(labels) * 0.45), 3.4))
        att = [sum(conf.get(t, {}).values()) for t in labels]
        eff = [sum(v.get(t, 0) for v in conf.values()) for t in labels]
        x = np.arange(len(labels))
        ax.bar(x - 0.2, att, 0.4, label="attempted (found grasps)")
        ax.bar(x + 0.2, eff, 0.4, label="effective (recognised)")
        ax.set_xticks(x, labels, rotation=90)
        ax.legend()
        ax.set_title(f"{hand}: attempted vs effective topology (cf. paper Fig. 11)")
        fig.tight_layout()
        save_figure(fig, out / f"{hand}_attempted_vs_effective.png")
        pts = [(c.get("object", {}).get("convexity"), len([g for g in c["grasps"] if _held(g, p0)]) / c["spec"]["per"])
               for c in cells if c["spec"]["hand"] == hand and c["status"] == "done" and c.get("object")]
        fig, ax = plt.subplots(figsize=(5, 3.4))
        if pts:
            cx, sr = np.array(pts).T
            bins = np.linspace(0, 1, 6)
            idx = np.clip(np.digitize(cx, bins) - 1, 0, 4)
            ax.bar((bins[:-1] + bins[1:]) / 2, [100 * sr[idx == i].mean() if (idx == i).any() else 0 for i in range(5)], 0.18)
        ax.set_xlabel("object convexity V / V_hull")
        ax.set_ylabel("SR %")
        ax.set_title(f"{hand}: SR by convexity ({p0})")
        fig.tight_layout()
        save_figure(fig, out / f"{hand}_sr_by_convexity.png")
        lines += [f"![]({hand}_sr_tc.png)", f"![]({hand}_attempted_vs_effective.png)", f"![]({hand}_sr_by_convexity.png)", ""]
    gallery = sorted(out.glob("gallery/*.png"))
    if gallery:
        lines.append("## Gallery")
        lines += [f"![]({g.relative_to(out)})" for g in gallery]
    path = out / "report.md"
    atomic_write_text(path, "\n".join(lines) + "\n")
    return path


def compare(a: dict, b: dict) -> str:
    width = 46
    rows = ["metric".ljust(width) + f"{'A':>12} {'B':>12}"]
    for hand in sorted(set(a["summary"]) | set(b["summary"])):
        ra, rb = a["summary"].get(hand, {}), b["summary"].get(hand, {})
        for proto in sorted(set(a["protocols"]) & set(b["protocols"])):
            for key in ("SR_per_topology_avg", "SR_all_attempts", "TC", "H_SR", "H_TC", "coverage_after_filter"):
                va, vb = ra.get(proto, {}).get(key), rb.get(proto, {}).get(key)
                rows.append(f"{hand}/{proto}/{key}".ljust(width) + f"{_fmt(va):>12} {_fmt(vb):>12}")
        for key in ("label_check_pass_rate", "force_closure_pass_rate", "final_check_pass_rate", "seconds_per_grasp",
                    "grasps_found"):
            rows.append(f"{hand}/{key}".ljust(width) + f"{_fmt(ra.get(key)):>12} {_fmt(rb.get(key)):>12}")
    return "\n".join(rows)


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.4f}"
    return str(v)
