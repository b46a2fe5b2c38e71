"""The bench report: report.md with its plots from the metrics summary (metrics/summary.py),
and `coto bench --compare`. No metric is computed here."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from cotograsp_sdk.io import atomic_write_text
from cotograsp_sdk.metrics.success_rate import cell_sr


def _rate(v) -> str:
    return "-" if v is None else f"{v:.2f}"


def write_report(out: Path, summary: dict, meta: dict, protocols: list[str], cells) -> Path:
    """cells: the metrics Cells the summary was computed from (for the convexity plot)."""
    from cotograsp_sdk.viz import plt, save_figure

    lines = [f"# CoToGrasp benchmark: {meta['objects_spec']}", "",
             f"hands {', '.join(summary)}; {meta['per']} grasps per object and topology; protocols {', '.join(protocols)}; "
             f"ablation `{meta['ablation']}`; seed {meta['seed']}; commit {meta['commit']}; machine {meta['machine']}", "",
             "SR over all attempts: held grasps / requested grasps. Ties in recognition are split: a grasp read "
             "as k tied topologies counts 1/k towards each (docs/metrics.md).", ""]
    lines += ["| hand | protocol | SR % (per-topology avg) | SR % (all attempts) | TC % | H_SR | H_TC | coverage | label-check pass | force-closure pass | final-check pass | s/grasp |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for hand, r in summary.items():
        for p in protocols:
            m = r[p]
            lines.append(f"| {hand} | {p} | {100 * m['SR_per_topology_avg']:.2f} | {100 * m['SR_all_attempts']:.2f} | {100 * m['TC']:.2f} | "
                         f"{m['H_SR']:.2f} | {m['H_TC']:.2f} | {m['coverage_after_filter']:.2f} | {_rate(r['label_check_pass_rate'])} | "
                         f"{_rate(r['force_closure_pass_rate'])} | {_rate(r['final_check_pass_rate'])} | "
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
        pts = [(c.convexity, cell_sr(c, p0)) for c in cells if c.hand == hand and c.convexity is not None]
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
        for proto in protocols:
            lines += _funnel_section(out, hand, proto, r[proto])
    gallery = sorted(out.glob("gallery/*.png"))
    if gallery:
        lines += ["## Gallery", "", f"The first held and the first failed grasp of each hand and topology under "
                  f"{protocols[0]}; each has a one-grasp file that `coto view` opens (commands run from this folder).", ""]
        for g in gallery:
            lines += [f"**{_caption(g)}**: `{_view_command(out, g, protocols[0])}`", "", f"![]({g.relative_to(out)})", ""]
    path = out / "report.md"
    atomic_write_text(path, "\n".join(lines) + "\n")
    write_html(out, lines, gallery, protocols[0])
    return path


def _caption(picture: Path) -> str:
    return picture.stem.replace("_", " ")


def _view_command(out: Path, picture: Path, protocol: str) -> str:
    """Relative to the report's folder, so the report still works when the folder is moved."""
    return f"coto view {picture.relative_to(out).with_suffix('.json')} --sim --protocol {protocol}"


def write_html(out: Path, lines: list[str], gallery: list[Path], protocol: str) -> Path:
    """report.html beside report.md: the same tables and plots, and the gallery as a grid of
    pictures with the `coto view` command of each."""
    import html

    from markdown_it import MarkdownIt

    body_md = "\n".join(lines[: lines.index("## Gallery")] if "## Gallery" in lines else lines)
    body = MarkdownIt("commonmark").enable("table").render(body_md)
    cards = "".join(
        f'<figure><a href="{html.escape(str(g.relative_to(out)))}"><img src="{html.escape(str(g.relative_to(out)))}" '
        f'alt="{html.escape(_caption(g))}"></a><figcaption><b>{html.escape(_caption(g))}</b><br>'
        f"<code>{html.escape(_view_command(out, g, protocol))}</code></figcaption></figure>" for g in gallery)
    page = (f"<!doctype html><html><head><meta charset=\"utf-8\"><title>CoToGrasp benchmark</title>"
            f"<style>{REPORT_CSS}</style></head><body>{body}"
            + (f"<h2>Gallery</h2><p>The first held and the first failed grasp of each hand and topology under "
               f"{html.escape(protocol)}; click a picture for full size; run the commands from this folder.</p><div class=\"gallery\">{cards}</div>" if gallery else "")
            + "</body></html>\n")
    path = out / "report.html"
    atomic_write_text(path, page)
    return path


#: report.html's style: readable tables and a picture grid, no scripts, no external files.
REPORT_CSS = (
    "body{font-family:system-ui,sans-serif;max-width:1400px;margin:2em auto;padding:0 1em;color:#222}"
    "table{border-collapse:collapse;margin:1em 0;font-size:90%}th,td{border:1px solid #ccc;padding:3px 7px;text-align:right}"
    "th{background:#f3f3f3}td:first-child,th:first-child{text-align:left}img{max-width:100%}"
    ".gallery{display:grid;grid-template-columns:repeat(auto-fill,minmax(600px,1fr));gap:1em}"
    "figure{margin:0;border:1px solid #ddd;padding:.5em}figcaption{font-size:85%}code{font-size:90%}")


def _funnel_section(out: Path, hand: str, proto: str, m: dict) -> list[str]:
    """The failure funnel (metrics/funnel.py) of one hand and protocol: a table of attempts by
    outcome and topology group, and a stacked bar per topology."""
    from cotograsp_sdk.viz import plt, save_figure

    groups = m["funnel_per_group"]
    order = list(m["funnel"])
    cols = sorted(groups)
    lines = [f"**{hand}, {proto}: where attempts ended** (failure funnel, docs/metrics.md; attempts per outcome)", "",
             "| outcome | " + " | ".join(cols) + " | all | % |", "|---|" + "---|" * (len(cols) + 2)]
    total = sum(m["funnel"].values()) or 1
    for o in order:
        lines.append(f"| {o} | " + " | ".join(str(groups[g].get(o, 0)) for g in cols)
                     + f" | {m['funnel'][o]} | {100 * m['funnel'][o] / total:.1f} |")
    lines.append("")
    per_topo = m["funnel_per_topology"]
    topo = sorted(per_topo, key=lambda t: int(t[1:]) if t[1:].isdigit() else 0)
    if topo and order:
        fig, ax = plt.subplots(figsize=(max(6, len(topo) * 0.45), 4.2))
        bottom = np.zeros(len(topo))
        colours = plt.get_cmap("tab20")
        for i, o in enumerate(order):
            v = np.array([per_topo[t].get(o, 0) for t in topo], dtype=float)
            ax.bar(np.arange(len(topo)), v, 0.7, bottom=bottom, label=o, color=colours(i % 20))
            bottom += v
        ax.set_xticks(np.arange(len(topo)), topo, rotation=90)
        ax.set_ylabel("attempts")
        ax.set_title(f"{hand}: where attempts ended ({proto})")
        ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.0, 1.0))
        fig.tight_layout()
        name = f"{hand}_funnel_{proto}.png"
        save_figure(fig, out / name)
        lines += [f"![]({name})", ""]
    return lines


def compare_rows(a: dict, b: dict) -> list[dict]:
    """The headline metrics of two results.json side by side: [{metric, a, b}]."""
    rows = []
    for hand in sorted(set(a["summary"]) | set(b["summary"])):
        ra, rb = a["summary"].get(hand, {}), b["summary"].get(hand, {})
        for proto in sorted(set(a["protocols"]) & set(b["protocols"])):
            for key in ("SR_all_attempts", "SR_per_topology_avg", "TC", "H_SR", "H_TC", "coverage_after_filter"):
                rows.append({"metric": f"{hand}/{proto}/{key}", "a": (ra.get(proto) or {}).get(key),
                             "b": (rb.get(proto) or {}).get(key)})
        for key in ("label_check_pass_rate", "force_closure_pass_rate", "final_check_pass_rate",
                    "closing_check_pass_rate", "seconds_per_grasp", "grasps_found"):
            rows.append({"metric": f"{hand}/{key}", "a": ra.get(key), "b": rb.get(key)})
    return rows


def compare(a: dict, b: dict) -> str:
    width = 46
    lines = ["metric".ljust(width) + f"{'A':>12} {'B':>12}"]
    lines += [r["metric"].ljust(width) + f"{_fmt(r['a']):>12} {_fmt(r['b']):>12}" for r in compare_rows(a, b)]
    return "\n".join(lines)


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.4f}"
    return str(v)
