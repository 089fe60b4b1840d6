"""Plots of a cell run: the cycle timeline (Gantt), J_KL and parameter convergence,
placement errors; and where a run's CPU goes (``benchmarks.step_cost --plot``)."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from systems.supervisor.records import CycleRecord  # noqa: E402

PHASE_COLOURS = {
    "acquire": "#4e79a7",
    "plan": "#59a14f",
    "approach": "#f28e2b",
    "grasp": "#e15759",
    "depart": "#edc948",
    "transfer": "#b07aa1",
    "place": "#76b7b2",
    "release": "#ff9da7",
    "retreat": "#9c755f",
    "wait": "#222222",
    "standby": "#bcbd22",
    "calibrate": "#17becf",
}


def plot_timeline(cycles: list[CycleRecord], path: Path) -> Path:
    """Gantt chart: one lane for the robot, one for vision, bars per phase."""
    fig, ax = plt.subplots(figsize=(11, 2.8))
    lanes = {"robot": 1, "vision": 0}
    seen: set[str] = set()
    for c in cycles:
        for p in c.phases:
            colour = PHASE_COLOURS.get(p.name, "#bab0ac")
            label = p.name if p.name not in seen else None
            seen.add(p.name)
            ax.barh(lanes.get(p.resource, 1), p.duration, left=p.t_start, height=0.6,
                    color=colour, edgecolor="white", label=label)
        ax.axvline(c.t_start, color="0.6", lw=0.6, ls=":")
        if c.kind == "rearrange":  # not a pick: an outer grasp that rearranged the pile
            ax.text(c.t_start, 1.42, "rearrange", fontsize=7, color="0.3", va="bottom")
    ax.set_yticks(list(lanes.values()), list(lanes.keys()))
    ax.set_xlabel("simulated time [s]")
    ax.set_title("Cycle timeline (paper Fig. 6): dotted lines start pick attempts "
                 "(and rearrangements)")
    if seen:
        ax.legend(ncol=min(len(seen), 6), fontsize=7, loc="upper center",
                  bbox_to_anchor=(0.5, -0.35))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_jkl(cycles: list[CycleRecord], threshold: float, path: Path) -> Path:
    """J_KL against time since the start of each transfer (log scale)."""
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for c in cycles:
        if not c.jkl_trace:
            continue
        t0 = c.jkl_trace[0][0]
        ts = [t - t0 for t, j in c.jkl_trace if math.isfinite(j) and j > 0]
        js = [j for _, j in c.jkl_trace if math.isfinite(j) and j > 0]
        ax.semilogy(ts, js, lw=1, label=f"pick {c.index}")
    if math.isfinite(threshold):
        ax.axhline(threshold, color="k", ls="--", lw=1, label="switch threshold")
    ax.set_xlabel("time since transfer start [s]")
    ax.set_ylabel("J_KL (Eq. 7)")
    ax.set_title("Symmetric KL divergence during the estimation trajectory")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
    else:
        ax.text(0.5, 0.5, "no estimation in this run (unknown mode)", ha="center",
                transform=ax.transAxes)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


FEATURE_LABELS = ("m [kg]", "I1 [kg m^2]", "I2 [kg m^2]", "I3 [kg m^2]")


def plot_convergence(cycles: list[CycleRecord], f_Q, path: Path) -> Path:
    """The estimate's invariant features f_o = [m, I1, I2, I3] (+- 1 std) during each
    estimation trajectory, against the reference f_Q (the part's geometry)."""
    fig, axes = plt.subplots(2, 2, figsize=(8, 5), sharex=True)
    drawn = False
    for c in cycles:
        tr = [row for row in c.features_trace if all(math.isfinite(v) for v in row)]
        if not tr:
            continue
        t0 = c.jkl_trace[0][0] if c.jkl_trace else tr[0][0]
        ts = [row[0] - t0 for row in tr]
        for k, ax in enumerate(axes.flat):
            mean = [row[1 + k] for row in tr]
            std = [row[5 + k] for row in tr]
            line, = ax.plot(ts, mean, lw=1, label=f"pick {c.index}")
            ax.fill_between(ts, [m - s for m, s in zip(mean, std)],
                            [m + s for m, s in zip(mean, std)], color=line.get_color(),
                            alpha=0.2, lw=0)
        drawn = True
    for k, ax in enumerate(axes.flat):
        if f_Q is not None:
            ax.axhline(float(f_Q[k]), color="k", ls="--", lw=1, label="reference f_Q")
        ax.set_ylabel(FEATURE_LABELS[k])
        if k >= 2:
            ax.set_xlabel("time since transfer start [s]")
    if drawn:
        # the first samples are far off: show the neighbourhood of the reference
        for k, ax in enumerate(axes.flat):
            if f_Q is not None:
                ref = float(f_Q[k])
                span = 0.5 * abs(ref) if k else 0.03 * abs(ref)
                ax.set_ylim(ref - span, ref + span)
        axes.flat[0].legend(fontsize=7)
    else:
        axes.flat[0].text(0.5, 0.5, "no estimation in this run (unknown mode)",
                          ha="center", transform=axes.flat[0].transAxes)
    fig.suptitle("Inertial features of the estimate (+- 1 std) and the reference")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_placement(cycles: list[CycleRecord], path: Path) -> Path:
    """Placement position and angle errors per successful pick."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(8, 3))
    idx = [c.index for c in cycles if math.isfinite(c.placement_error_mm)]
    a1.bar(idx, [c.placement_error_mm for c in cycles if math.isfinite(c.placement_error_mm)])
    a1.set_xlabel("pick")
    a1.set_ylabel("position error [mm]")
    idx2 = [c.index for c in cycles if math.isfinite(c.angle_error_deg)]
    a2.bar(idx2, [c.angle_error_deg for c in cycles if math.isfinite(c.angle_error_deg)],
           color="#e15759")
    a2.set_xlabel("pick")
    a2.set_ylabel("grasp angle error [deg]")
    fig.suptitle("Placement errors")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_step_cost(modes: dict[str, list[dict]], path: Path, step_s: float = 0.002) -> Path:
    """CPU per simulated step over each run (``benchmarks.step_cost`` chunk rows: ``t``,
    ``phase``, ``awake``, ``diagram_ms_per_step``, ``plant_ms_per_step``): the plant's
    share and the rest of the Diagram stacked (the plant's estimate, timed at the chunk's
    first state, clipped to the chunk's measured step), the phase as a strip below, and the
    step itself (``step_s``) as the line a real-time run must stay under."""
    fig, axes = plt.subplots(len(modes), 1, figsize=(11, 2.9 * len(modes) + 0.5),
                             squeeze=False)
    phases: dict[str, str] = {}
    for ax, (mode, rows) in zip(axes[:, 0], modes.items()):
        t = [r["t"] for r in rows]
        widths = [b - a for a, b in zip(t, t[1:])] + [0.1]
        plant = [min(r["plant_ms_per_step"], r["diagram_ms_per_step"]) for r in rows]
        rest = [r["diagram_ms_per_step"] - p for r, p in zip(rows, plant)]
        ax.bar(t, plant, widths, align="edge", color="#4e79a7", label="plant's step (SAP)")
        ax.bar(t, rest, widths, bottom=plant, align="edge", color="#f28e2b",
               label="rest of the Diagram")
        ax.axhline(1e3 * step_s, color="k", lw=1.0, ls="--",
                   label=f"real time ({1e3 * step_s:g} ms a step)")
        top = max([r["diagram_ms_per_step"] for r in rows] + [2e3 * step_s])
        for x, w, r in zip(t, widths, rows):
            phases.setdefault(r["phase"], PHASE_COLOURS.get(r["phase"], "#bab0ac"))
            ax.add_patch(plt.Rectangle((x, -0.09 * top), w, 0.06 * top, lw=0,
                                       color=phases[r["phase"]]))
        awake = [r["awake"] for r in rows]
        twin = ax.twinx()
        twin.step(t, awake, where="post", color="0.35", lw=0.8, label="awake parts (right)")
        twin.legend(fontsize=7, loc="upper left")
        twin.set_ylabel("awake parts", fontsize=8)
        twin.set_ylim(0, max(awake + [1]) * 2.2)
        ax.set_ylim(-0.1 * top, 1.05 * top)
        ax.set_xlim(0, t[-1] + widths[-1] if t else 1)
        ax.set_ylabel("CPU ms per step")
        ax.set_title(f"{mode} mode: CPU per {1e3 * step_s:g} ms step (phase strip below)",
                     fontsize=9)
        ax.legend(fontsize=7, loc="upper right")
    axes[-1, 0].set_xlabel("simulated time [s]")
    fig.legend([plt.Rectangle((0, 0), 1, 1, color=c) for c in phases.values()],
               list(phases), ncol=min(len(phases), 10), fontsize=7, loc="lower center",
               title="phase strip", title_fontsize=7)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
