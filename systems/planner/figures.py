"""Figures in the style of the paper: Fig. 2 (depth, C, hypotheses, chosen pose with the
gripper footprint) and Fig. 3 (kernel, patch, binary, skeleton, fitted line)."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from models.specs import GripperSpec  # noqa: E402
from systems.planner.types import (  # noqa: E402
    CameraIntrinsics,
    GraspMode,
    GraspPose,
    PlanResult,
    Verdict,
)


def footprint_polygons(pose: GraspPose, gripper: GripperSpec, intrinsics: CameraIntrinsics,
                       mode: GraspMode) -> list[np.ndarray]:
    """Pixel polygons (4, 2) of the two jaws (at the contacts) and the palm, at depth z."""
    g = gripper
    half_w = pose.width / 2.0 if mode is GraspMode.OUTER else pose.width / 2.0 - g.jaw_size[0]
    jy = g.jaw_size[1] / 2.0
    rects = [(half_w, half_w + g.jaw_size[0], -jy, jy),
             (-half_w - g.jaw_size[0], -half_w, -jy, jy),
             (-g.palm_size[0] / 2, g.palm_size[0] / 2, -g.palm_size[1] / 2, g.palm_size[1] / 2)]
    c, s = math.cos(pose.phi), math.sin(pose.phi)
    out = []
    for x0, x1, y0, y1 in rects:
        corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
        X = pose.p_CG[0] + c * corners[:, 0] - s * corners[:, 1]
        Y = pose.p_CG[1] + s * corners[:, 0] + c * corners[:, 1]
        out.append(np.stack([intrinsics.fx * X / pose.z + intrinsics.cx,
                             intrinsics.fy * Y / pose.z + intrinsics.cy], axis=1))
    return out


def _depth_show(ax, depth: np.ndarray, title: str):
    shown = np.where(np.isfinite(depth) & (depth > 0), depth, np.nan)
    ax.imshow(shown, cmap="gray", interpolation="nearest")  # dark = close to the camera
    ax.set_title(title, fontsize=9)
    ax.set_axis_off()


def figure2(depth: np.ndarray, result: PlanResult, gripper: GripperSpec,
            intrinsics: CameraIntrinsics, mode: GraspMode, path: Path) -> None:
    fig, axes = plt.subplots(1, 4, figsize=(16, 4.2))
    _depth_show(axes[0], depth, "(a) depth image (dark = close)")
    dbg = result.debug
    if dbg is not None and dbg.correlation.size:
        k = dbg.downsample
        h, w = dbg.correlation.shape
        extent = (dbg.origin[0] - 0.5, dbg.origin[0] + w * k - 0.5,
                  dbg.origin[1] + h * k - 0.5, dbg.origin[1] - 0.5)
        axes[1].imshow(dbg.correlation, cmap="gray", extent=extent, interpolation="nearest")
        u0, v0, u1, v1 = dbg.roi
        axes[1].add_patch(plt.Rectangle((u0 - 0.5, v0 - 0.5), u1 - u0, v1 - v0, fill=False,
                                        ec="tab:blue", lw=0.8))
    axes[1].set_title("(b) correlation C (bright = high, low surroundings)", fontsize=9)
    axes[1].set_axis_off()
    _depth_show(axes[2], depth, "(c) hypotheses (extrema of C)")
    for i, hyp in enumerate(result.hypotheses):
        ok = hyp.verdict is Verdict.ACCEPTED
        axes[2].plot(hyp.u, hyp.v, "s" if ok else "x", ms=7 if ok else 5,
                     mfc="none", color="lime" if ok else "red", mew=1.5)
        if i < 12:
            axes[2].annotate(str(i), (hyp.u, hyp.v), color="yellow", fontsize=6,
                             xytext=(3, 3), textcoords="offset points")
    _depth_show(axes[3], depth, "(d) valid gripper pose, footprint")
    if result.best is not None:
        for poly, color in zip(footprint_polygons(result.best, gripper, intrinsics, mode),
                               ("orange", "orange", "deepskyblue")):
            axes[3].add_patch(plt.Polygon(poly, closed=True, fill=False, ec=color, lw=1.2))
        b = result.best
        axes[3].plot(b.u, b.v, "+", color="lime", ms=8)
        axes[3].set_title(f"(d) phi = {math.degrees(b.phi):.1f} deg, d_a = {b.d_a * 1e3:.0f} mm",
                          fontsize=9)
    if dbg is not None and dbg.correlation.size:  # zoom on the correlated region
        k = dbg.downsample
        h, w = dbg.correlation.shape
        for ax in axes:
            ax.set_xlim(dbg.origin[0] - 0.5, dbg.origin[0] + w * k - 0.5)
            ax.set_ylim(dbg.origin[1] + h * k - 0.5, dbg.origin[1] - 0.5)
    fig.suptitle(f"{result.status.value}: {result.total_s * 1e3:.1f} ms "
                 f"(correlation {result.correlation_s * 1e3:.1f}, "
                 f"evaluation {result.evaluation_s * 1e3:.1f})", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def figure3(result: PlanResult, path: Path) -> None:
    fig, axes = plt.subplots(1, 5, figsize=(16, 3.6))
    dbg = result.debug
    titles = ("(a) filter kernel K'_G", "(b) patch", "(c) binary", "(d) skeleton",
              "(e) fitted line")
    for ax, t in zip(axes, titles):
        ax.set_title(t, fontsize=9)
        ax.set_axis_off()
    if dbg is not None and dbg.kernel.size:
        lim = float(np.abs(dbg.kernel).max())
        axes[0].imshow(dbg.kernel, cmap="RdBu_r", vmin=-lim, vmax=lim, interpolation="nearest")
    patch = None
    if dbg is not None and dbg.patches:
        accepted = [i for i, h in enumerate(result.hypotheses) if h.verdict is Verdict.ACCEPTED]
        chosen = [p for p in dbg.patches if accepted and p.index == accepted[0]]
        patch = chosen[0] if chosen else dbg.patches[0]
    if patch is not None:
        axes[1].imshow(patch.depth, cmap="gray", interpolation="nearest")
        axes[2].imshow(patch.binary, cmap="gray", interpolation="nearest")
        axes[3].imshow(patch.skeleton, cmap="gray", interpolation="nearest")
        axes[4].imshow(patch.binary, cmap="gray", alpha=0.35, interpolation="nearest")
        sv, su = np.nonzero(patch.skeleton)
        axes[4].plot(su, sv, ".", color="tab:blue", ms=3)
        n = max(patch.binary.shape)
        p0, d = patch.line_point, patch.line_dir
        axes[4].plot([p0[0] - n * d[0], p0[0] + n * d[0]], [p0[1] - n * d[1], p0[1] + n * d[1]],
                     "-", color="red", lw=1.5)
        axes[4].set_xlim(-0.5, patch.binary.shape[1] - 0.5)
        axes[4].set_ylim(patch.binary.shape[0] - 0.5, -0.5)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
