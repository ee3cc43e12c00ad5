#!/usr/bin/env python3
"""A live latency report read at a glance, from `arfluid run --profile/--trace`.

    python3 profiling/report.py --profile P.json [--trace T.json] [--frames DIR/frames.csv] --out DIR

writes into DIR:
  latency_histogram.png  per-frame capture->render latency (from frames.csv, else
                         from the trace), p50/p99 and the frame period marked,
                         warm-up frames stacked apart
  timeline.png           one row per pipeline thread, the trace's slices as bars
                         coloured by stage over a short window (0.5 s by default,
                         in the middle of the run), frame ids on the bars
  report.md              the profile's tables (per-stage p50/p90/p99/max and
                         counts, throughput, frames, drops by queue, the sim's
                         late/skipped steps, errors against the synthetic truth),
                         the per-frame figures, thread busy time, links to the PNGs

profiling/README.md ("Reading a live latency report") says how to read them.
A missing or malformed input is one line naming the file, exit 2.
Needs matplotlib (Debian: python3-matplotlib, installed by scripts/setup.sh).
"""

import argparse
import csv
import json
import math
import os
import sys

PROG = "report.py"
STAGE_COLOURS = {  # the live pipeline's slice names (src/live/live_pipeline.cpp)
    "capture": "#4c78a8",
    "pose": "#f58518",
    "sim_step": "#54a24b",
    "mesh": "#b279a2",
    "render": "#e45756",
}
SPARE_COLOURS = ["#72b7b2", "#eeca3b", "#9d755d", "#bab0ac", "#ff9da6"]
NO_FRAME = -1  # a slice serving no frame (a sim step before the first pose)


class InputError(Exception):
    def __init__(self, path, what):
        super().__init__(f"{path}: {what}")


def number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


# ---------------------------------------------------------------- inputs


def read_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except OSError as e:
        raise InputError(path, f"cannot read: {e.strerror}") from None
    except UnicodeDecodeError:
        raise InputError(path, "not JSON: not UTF-8 text") from None
    except json.JSONDecodeError as e:
        raise InputError(path, f"not JSON: {e.msg} at line {e.lineno} column {e.colno}") from None


def load_profile(path):
    p = read_json(path)
    if not isinstance(p, dict):
        raise InputError(path, "not a profile: the top level is not an object")
    lat = p.get("latency_ms")
    if not isinstance(lat, dict) or not lat:
        raise InputError(path, 'not a profile: no "latency_ms" object of stages')
    for stage, q in lat.items():
        if not isinstance(q, dict) or not all(number(q.get(k)) for k in ("count", "p50", "p90", "p99", "max")):
            raise InputError(path, f'not a profile: latency_ms."{stage}" lacks numeric count/p50/p90/p99/max')
    for section in ("throughput_per_s", "frames", "drops", "sim", "truth"):
        if section in p and not isinstance(p[section], dict):
            raise InputError(path, f'not a profile: "{section}" is not an object')
    return p


def load_trace(path):
    """Chrome trace JSON -> (thread names by tid, slices, instants by name, flows by id)."""
    t = read_json(path)
    events = t.get("traceEvents") if isinstance(t, dict) else t
    if not isinstance(events, list):
        raise InputError(path, 'not a Chrome trace: no "traceEvents" list')
    threads, slices, instants, flows = {}, [], {}, {}
    for i, e in enumerate(events):
        if not isinstance(e, dict):
            raise InputError(path, f"not a Chrome trace: traceEvents[{i}] is not an object")
        ph = e.get("ph")
        if ph == "M":
            if e.get("name") == "thread_name" and isinstance(e.get("args"), dict):
                threads[e.get("tid")] = str(e["args"].get("name", e.get("tid")))
            continue
        if ph not in ("X", "i", "I", "s", "t", "f"):
            continue
        if not number(e.get("ts")) or (ph == "X" and not number(e.get("dur"))):
            raise InputError(path, f"not a Chrome trace: traceEvents[{i}] ({ph} {e.get('name')}) lacks a numeric ts/dur")
        args = e.get("args") if isinstance(e.get("args"), dict) else {}
        frame = args.get("frame_id", NO_FRAME)
        frame = frame if isinstance(frame, int) else NO_FRAME
        if ph == "X":
            slices.append((e.get("tid"), str(e.get("name")), float(e["ts"]), float(e["dur"]), frame))
        elif ph in ("i", "I"):
            instants.setdefault(str(e.get("name")), []).append((e.get("tid"), float(e["ts"]), frame))
        else:
            flows.setdefault(e.get("id"), []).append((float(e["ts"]), e.get("tid")))
    if not slices:
        raise InputError(path, 'not a pipeline trace: no slices ("ph": "X")')
    for tid, *_ in slices:
        threads.setdefault(tid, f"thread {tid}")
    return {"threads": threads, "slices": slices, "instants": instants, "flows": flows}


def load_frames(path):
    """frames.csv of a headless run -> [(t_s, latency_ms)] per rendered frame."""
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        raise InputError(path, f"cannot read: {e.strerror}") from None
    except (UnicodeDecodeError, csv.Error) as e:
        raise InputError(path, f"not a frames.csv: {e}") from None
    if not rows or "latency_ms" not in rows[0] or "t" not in rows[0]:
        raise InputError(path, 'not a frames.csv: no header with "t" and "latency_ms"')
    it, il = rows[0].index("t"), rows[0].index("latency_ms")
    out = []
    for n, row in enumerate(rows[1:], start=2):
        try:
            t, lat = float(row[it]), float(row[il])
        except (IndexError, ValueError):
            raise InputError(path, f"not a frames.csv: line {n} has no numeric t/latency_ms") from None
        if math.isfinite(t) and math.isfinite(lat):
            out.append((t, lat))
    if not out:
        raise InputError(path, "not a frames.csv: no frames")
    return out


def frames_from_trace(trace):
    """Per-frame capture->render latency from the trace: the grab point to the
    present point (what frames.csv and the profile measure); without those, the
    first capture slice's start to the last render slice's end (which also holds
    the headless PNG write)."""
    t0 = min(s[2] for s in trace["slices"])
    start, end = {}, {}
    for name, table, pick in (("grab", start, min), ("present", end, max)):
        for _, ts, frame in trace["instants"].get(name, []):
            if frame != NO_FRAME:
                table[frame] = pick(table.get(frame, ts), ts)
    if not start or not end:
        start, end = {}, {}
        for _, name, ts, dur, frame in trace["slices"]:
            if frame == NO_FRAME:
                continue
            if name == "capture":
                start[frame] = min(start.get(frame, ts), ts)
            elif name == "render":
                end[frame] = max(end.get(frame, ts + dur), ts + dur)
    return [((start[f] - t0) / 1e6, (end[f] - start[f]) / 1e3) for f in sorted(start) if f in end and end[f] >= start[f]]


# ---------------------------------------------------------------- figures


def quantile(sorted_values, q):
    """Nearest rank: the smallest value with at least q of the values at or below it."""
    if not sorted_values:
        return float("nan")
    k = max(0, min(len(sorted_values) - 1, math.ceil(q * len(sorted_values)) - 1))
    return sorted_values[k]


def summary(values):
    v = sorted(values)
    return {"count": len(v), "p50": quantile(v, 0.5), "p90": quantile(v, 0.9), "p99": quantile(v, 0.99),
            "max": v[-1] if v else float("nan")}


def save(fig, path):
    tmp = path + ".tmp"
    fig.savefig(tmp, format="png", dpi=110)
    os.replace(tmp, path)


def plot_histogram(plt, frames, source, profile, warmup_s, path):
    from matplotlib.ticker import FuncFormatter, LogLocator

    lat = sorted(v for _, v in frames)
    warm = [v for t, v in frames if t < warmup_s]
    steady = [v for t, v in frames if t >= warmup_s]
    lo, hi = max(min(lat), 0.05), max(max(lat), 0.1)
    if hi <= lo * 1.05:
        lo, hi = lo / 1.5, hi * 1.5
    bins = [lo * (hi / lo) ** (i / 40) for i in range(41)]
    fig, ax = plt.subplots(figsize=(10, 5))
    data, labels, colours = [steady], [f"after the first {warmup_s:g} s ({len(steady)} frames)"], ["#4c78a8"]
    if warm:
        data.insert(0, warm)
        labels.insert(0, f"first {warmup_s:g} s, warm-up ({len(warm)} frames)")
        colours.insert(0, "#bab0ac")
    ax.hist(data, bins=bins, stacked=True, color=colours, label=labels, edgecolor="white", linewidth=0.5)
    ax.set_xscale("log")
    ax.xaxis.set_major_locator(LogLocator(base=10, subs=(1, 2, 5)))
    ax.xaxis.set_minor_locator(LogLocator(base=10, subs=range(1, 10)))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x:g}"))
    p50, p99 = quantile(lat, 0.5), quantile(lat, 0.99)
    ax.axvline(p50, color="black", linewidth=1.5, label=f"p50 {p50:.1f} ms (all frames)")
    ax.axvline(p99, color="black", linewidth=1.5, linestyle="--", label=f"p99 {p99:.1f} ms (all frames)")
    fps = profile.get("fps")
    if number(fps) and fps > 0 and lo <= 1000 / fps <= hi * 1.5:
        ax.axvline(1000 / fps, color="#e45756", linewidth=1, linestyle=":",
                   label=f"frame period {1000 / fps:.1f} ms ({fps:g} fps)")
    ax.set_xlabel("capture -> render latency per frame, ms (log scale)")
    ax.set_ylabel("frames")
    ax.set_title(f"capture -> render latency: {len(lat)} frames, from {source}\n{describe_run(profile)}", fontsize=10)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    save(fig, path)
    plt.close(fig)


def thread_order(trace):
    return sorted(trace["threads"], key=lambda tid: (not isinstance(tid, int), tid if isinstance(tid, int) else 0, str(tid)))


def plot_timeline(plt, trace, profile, window_s, at_s, path):
    from matplotlib.patches import Patch
    from matplotlib.lines import Line2D

    slices = trace["slices"]
    t0 = min(s[2] for s in slices)
    t1 = max(s[2] + s[3] for s in slices)
    run_s = (t1 - t0) / 1e6
    window_s = min(window_s, run_s) if run_s > 0 else window_s
    start_s = at_s if at_s is not None else max(0.0, run_s / 2 - window_s / 2)
    w0, w1 = t0 + start_s * 1e6, t0 + (start_s + window_s) * 1e6
    tids = [tid for tid in thread_order(trace) if any(s[0] == tid for s in slices)]
    row = {tid: len(tids) - 1 - i for i, tid in enumerate(tids)}  # first thread on top
    colours = dict(STAGE_COLOURS)
    for name in sorted({s[1] for s in slices}):
        if name not in colours:
            colours[name] = SPARE_COLOURS[len(colours) % len(SPARE_COLOURS)]

    fig, ax = plt.subplots(figsize=(14, 1.2 + 0.9 * len(tids)))
    ms = lambda ts: (ts - w0) / 1e3  # noqa: E731
    span_ms = (w1 - w0) / 1e3
    busy = {tid: 0.0 for tid in tids}
    for tid, name, ts, dur, frame in slices:
        a, b = max(ts, w0), min(ts + dur, w1)
        if b <= a and not (dur == 0 and w0 <= ts <= w1):
            continue
        busy[tid] += b - a
        y = row[tid]
        # sim_step and mesh share the sim thread: a step in the lower half, a mesh in the upper.
        lower, height = (y - 0.35, 0.7)
        if name == "sim_step":
            lower, height = (y - 0.35, 0.33)
        elif name == "mesh":
            lower, height = (y + 0.02, 0.33)
        ax.broken_barh([(ms(a), max(ms(b) - ms(a), span_ms / 2000))], (lower, height), facecolors=colours[name],
                       edgecolor="white", linewidth=0.3)
        if frame == NO_FRAME:
            continue
        if (ms(b) - ms(a)) > span_ms / 70:  # the id inside a wide bar
            ax.text((ms(a) + ms(b)) / 2, lower + height / 2, str(frame), ha="center", va="center", fontsize=6,
                    color="white", clip_on=True)
        elif name != "sim_step":  # above a narrow one (sim steps are too many to label)
            ax.text(ms(a), lower + height + 0.02, str(frame), ha="center", va="bottom", fontsize=5.5,
                    color="#333333", clip_on=True)
    # Flow arrows: each frame from thread to thread, as in Perfetto.
    for points in trace["flows"].values():
        points = sorted(p for p in points if p[1] in row)
        for (ta, ida), (tb, idb) in zip(points, points[1:]):
            if tb < w0 or ta > w1 or ida == idb:
                continue
            ax.annotate("", xy=(ms(tb), row[idb]), xytext=(ms(ta), row[ida]),
                        arrowprops=dict(arrowstyle="->", color="#555555", alpha=0.35, linewidth=0.6))
    grabs = sorted(ts for _, ts, _ in trace["instants"].get("grab", []) if w0 <= ts <= w1)
    for ts in grabs:
        ax.axvline(ms(ts), color="#999999", linewidth=0.6, linestyle=":", zorder=0)
    presents = [(tid, ts) for tid, ts, _ in trace["instants"].get("present", []) if w0 <= ts <= w1 and tid in row]
    if presents:
        ax.plot([ms(ts) for _, ts in presents], [row[tid] + 0.42 for tid, _ in presents], "v", color="black",
                markersize=3, linestyle="none")
    ax.set_yticks([row[t] for t in tids])
    ax.set_yticklabels([f"{trace['threads'][t]}\n{100 * busy[t] / (w1 - w0):.0f}% busy" for t in tids], fontsize=8)
    ax.set_ylim(-0.6, len(tids) - 0.4)
    ax.set_xlim(0, span_ms)
    ax.set_xlabel(f"ms from {start_s:.3f} s into the run (window {window_s:g} s of {run_s:.2f} s)")
    ax.set_title(f"per-stage timeline: slices coloured by stage, frame id on each, arrows follow a frame\n"
                 f"{describe_run(profile)}", fontsize=10)
    handles = [Patch(facecolor=colours[n], label=n) for n in colours if any(s[1] == n for s in slices)]
    if grabs:
        fps = profile.get("fps")
        period = f", frame period {1000 / fps:.1f} ms" if number(fps) and fps > 0 else ""
        handles.append(Line2D([], [], color="#999999", linestyle=":", label=f"grab{period}"))
    if presents:
        handles.append(Line2D([], [], marker="v", color="black", linestyle="none", markersize=4, label="present"))
    ax.legend(handles=handles, fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    ax.grid(axis="x", alpha=0.2)
    fig.tight_layout()
    save(fig, path)
    plt.close(fig)
    return start_s, window_s, {tid: busy[tid] / (w1 - w0) for tid in tids}


# ---------------------------------------------------------------- Markdown


def describe_run(p):
    parts = []
    if "source" in p:
        parts.append(str(p["source"]))
    if number(p.get("width")) and number(p.get("height")):
        parts.append(f"{p['width']}x{p['height']}")
    if number(p.get("fps")):
        parts.append(f"{p['fps']:g} fps")
    if "realtime" in p:
        parts.append("real time" if p["realtime"] else "lock-step")
    if number(p.get("particles")):
        parts.append(f"{p['particles']} particles")
    if number(p.get("wall_s")):
        parts.append(f"{p['wall_s']:.2f} s")
    return ", ".join(parts)


def cell(v, digits=3):
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "—" if not math.isfinite(v) else f"{v:.{digits}f}"
    return "—" if v is None else str(v)


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" if i == 0 else "---:" for i in range(len(header))) + "|"]
    out += ["| " + " | ".join(cell(c) if not isinstance(c, str) else c for c in r) + " |" for r in rows]
    return out


LABELS = {  # the profile's keys, as the summary line of arfluid run words them
    "sim_steps": "sim steps",
    "world_found": "board found",
    "tool_found": "tool found",
    "max_penetrations": "max particles inside a solid or outside the tank",
    "nan": "NaN seen",
    "camera_position_mm": "camera position, mm",
    "camera_rotation_deg": "camera rotation, deg",
    "tool_solid_mm": "tool solid, mm",
}


def label(key):
    return LABELS.get(key, key.replace("_", " "))


def quantile_rows(section):
    return [[label(name), q["count"], q["p50"], q["p90"], q["p99"], q["max"]] for name, q in section.items()
            if isinstance(q, dict)]


def write_markdown(path, args, profile, frames, frames_source, warmup_s, timeline, trace, images):
    p = profile
    md = ["# Live latency report", "", describe_run(p) + (f"; scene `{p['scene']}`" if "scene" in p else "") + ".", ""]
    inputs = [f"profile `{args.profile}`"]
    if args.trace:
        inputs.append(f"trace `{args.trace}`")
    if args.frames:
        inputs.append(f"frames `{args.frames}`")
    md += ["Inputs: " + ", ".join(inputs) + ". How to read this: profiling/README.md, "
           "\"Reading a live latency report\".", ""]
    for name, title in images:
        md += [f"[![{title}]({name})]({name})", ""]
    if not frames:
        md += ["No latency histogram: it needs `--frames` (a headless run's frames.csv) or `--trace`.", ""]
    if not trace:
        md += ["No timeline: it needs `--trace`.", ""]

    md += ["## Latency by stage (ms)", "",
           "From the profile; each figure is the middle of a histogram bucket, within 3 % of the true value. "
           "The queue rows are the time a frame waited between two stages.", ""]
    md += table(["stage", "count", "p50", "p90", "p99", "max"], quantile_rows(p["latency_ms"])) + [""]

    if frames:
        md += ["## Capture -> render, frame by frame (ms)", "",
               f"Exact per-frame values from {frames_source}, the data of the histogram.", ""]
        rows = [["all frames", *summary([v for _, v in frames]).values()]]
        steady = [v for t, v in frames if t >= warmup_s]
        if warmup_s > 0 and steady and len(steady) < len(frames):
            rows.append([f"after the first {warmup_s:g} s", *summary(steady).values()])
        md += table(["frames", "count", "p50", "p90", "p99", "max"], rows) + [""]

    tp = p.get("throughput_per_s")
    if tp:
        md += ["## Throughput (per second)", ""] + table([label(k) for k in tp], [list(tp.values())]) + [""]
    fr = p.get("frames")
    if fr:
        md += ["## Frames", ""] + table([label(k) for k in fr], [list(fr.values())]) + [""]
    drops = p.get("drops")
    if drops:
        md += ["## Drops by queue", ""] + table(["queue", "dropped"], [[k, v] for k, v in drops.items()]) + [""]
    sim = p.get("sim")
    if sim:
        rows = [[label(k), v] for k, v in sim.items()]
        steps, late, skipped = sim.get("steps"), sim.get("late"), sim.get("skipped")
        if all(number(x) for x in (steps, late, skipped)) and steps + skipped > 0:
            rows.append(["on time", f"{100 * (1 - (late + skipped) / (steps + skipped)):.2f} %"])
        md += ["## Simulation", "", "late: a step run after its due time and caught up; skipped: older late steps "
               "dropped; on time = 1 - (late + skipped) / (steps + skipped).", ""]
        md += table(["", "value"], rows) + [""]
    truth = p.get("truth")
    if truth:
        rows = quantile_rows(truth)
        md += ["## Against the synthetic truth", ""]
        if rows and all(r[1] == 0 for r in rows):
            md += ["No truth (not the synthetic source).", ""]
        else:
            md += table(["error", "count", "p50", "p90", "p99", "max"], rows) + [""]

    if trace and timeline:
        start_s, window_s, busy_window = timeline
        t0 = min(s[2] for s in trace["slices"])
        run_us = max(s[2] + s[3] for s in trace["slices"]) - t0
        rows = []
        for tid in thread_order(trace):
            mine = [s for s in trace["slices"] if s[0] == tid]
            if not mine:
                continue
            longest = max(mine, key=lambda s: s[3])
            stages = sorted({s[1] for s in mine})
            rows.append([trace["threads"][tid], ", ".join(stages), len(mine),
                         f"{100 * sum(s[3] for s in mine) / run_us:.0f} %" if run_us > 0 else "—",
                         f"{100 * busy_window.get(tid, 0):.0f} %",
                         f"{longest[3] / 1e3:.2f} ({longest[1]}, frame {longest[4]})"])
        md += ["## Threads in the trace", "",
               f"Busy: the share of the time the thread spent inside slices, over the whole trace and over the "
               f"timeline's window ({window_s:g} s from {start_s:.3f} s).", ""]
        md += table(["thread", "stages", "slices", "busy (run)", "busy (window)", "longest slice, ms"], rows) + [""]

    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write("\n".join(md))
    os.replace(tmp, path)


# ---------------------------------------------------------------- main


def import_pyplot():
    """matplotlib's pyplot on the Agg backend; a Python without it (say a pyenv
    one ahead of Debian's on PATH) hands over to /usr/bin/python3 once."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        return plt
    except ImportError:
        system = "/usr/bin/python3"
        if (os.path.exists(system) and os.path.realpath(sys.executable) != os.path.realpath(system)
                and not os.environ.get("ARFLUID_REPORT_REEXEC")):
            os.environ["ARFLUID_REPORT_REEXEC"] = "1"
            os.execv(system, [system, os.path.abspath(__file__)] + sys.argv[1:])
        print(f"{PROG}: matplotlib is missing: install python3-matplotlib (bash scripts/setup.sh)", file=sys.stderr)
        sys.exit(1)


def main(argv=None):
    ap = argparse.ArgumentParser(
        prog=PROG, description="A live latency report (histogram and timeline PNGs, a Markdown table) from "
        "`arfluid run --profile P.json --trace T.json` and a headless run's frames.csv.")
    ap.add_argument("--profile", required=True, help="profile JSON written by arfluid run --profile")
    ap.add_argument("--trace", help="Chrome trace JSON written by arfluid run --trace (the timeline needs it)")
    ap.add_argument("--frames", help="frames.csv of a headless run (per-frame latency; else taken from the trace)")
    ap.add_argument("--out", required=True, help="folder for latency_histogram.png, timeline.png, report.md")
    ap.add_argument("--window", type=float, default=0.5, help="timeline window, seconds (default 0.5)")
    ap.add_argument("--at", type=float, help="timeline window start, seconds into the trace (default: centred)")
    ap.add_argument("--warmup", type=float, default=1.0,
                    help="seconds counted as warm-up, stacked apart in the histogram (default 1; 0: none)")
    args = ap.parse_args(argv)
    for name in ("window", "warmup"):
        v = getattr(args, name)
        if not math.isfinite(v) or v < 0 or (name == "window" and v == 0):
            ap.error(f"--{name} {v:g}: wants a positive number of seconds")
    if args.at is not None and (not math.isfinite(args.at) or args.at < 0):
        ap.error(f"--at {args.at:g}: wants seconds >= 0")

    try:
        profile = load_profile(args.profile)
        trace = load_trace(args.trace) if args.trace else None
        frames, frames_source = None, None
        if args.frames:
            frames, frames_source = load_frames(args.frames), os.path.basename(args.frames)
        elif trace:
            frames, frames_source = frames_from_trace(trace) or None, "the trace (grab to present)"
        if trace and args.at is not None:
            run_s = (max(s[2] + s[3] for s in trace["slices"]) - min(s[2] for s in trace["slices"])) / 1e6
            if args.at >= run_s:
                print(f"{PROG}: --at {args.at:g}: past the end of {args.trace} ({run_s:.2f} s)", file=sys.stderr)
                return 2
        try:
            os.makedirs(args.out, exist_ok=True)
        except OSError as e:
            raise InputError(args.out, f"cannot create the output folder: {e.strerror}") from None
    except InputError as e:
        print(f"{PROG}: {e}", file=sys.stderr)
        return 2

    plt = import_pyplot()
    images, written = [], []
    hist_path, timeline_path = os.path.join(args.out, "latency_histogram.png"), os.path.join(args.out, "timeline.png")
    if frames:
        plot_histogram(plt, frames, frames_source, profile, args.warmup, hist_path)
        images.append(("latency_histogram.png", "capture-to-render latency histogram"))
        written.append(hist_path)
    else:
        print(f"{PROG}: no per-frame latency (give --frames or --trace): no latency_histogram.png", file=sys.stderr)
    timeline = None
    if trace:
        timeline = plot_timeline(plt, trace, profile, args.window, args.at, timeline_path)
        images.append(("timeline.png", "per-stage timeline"))
        written.append(timeline_path)
    else:
        print(f"{PROG}: no --trace: no timeline.png", file=sys.stderr)
    md_path = os.path.join(args.out, "report.md")
    write_markdown(md_path, args, profile, frames, frames_source, args.warmup, timeline, trace, images)
    written.append(md_path)
    print(f"{PROG}: wrote " + ", ".join(written))
    return 0


if __name__ == "__main__":
    sys.exit(main())
