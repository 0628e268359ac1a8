"""Figures of the Sec. 4 experiments (PNG, matplotlib's Agg backend)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fishmj.files import atomic_path
from fishmj.geometry import POOL_SIZE, target_error  # noqa: E402
from fishmj.suite.episode import Episode  # noqa: E402
from fishmj.suite.summary import SQUARE_WINDOW_S  # noqa: E402

POOL = (0.0, POOL_SIZE)


def _save(fig, path: Path) -> str:
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    return str(path)


def _pool_axes(ax, title: str) -> None:
    ax.set_xlim(*POOL)
    ax.set_ylim(*POOL)
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title)


def _errors(ep: Episode, fish: int) -> tuple[np.ndarray, np.ndarray]:
    d, phi = target_error(ep.states[:, fish], ep.targets[:, fish])
    return d, np.rad2deg(phi)


def fix_point(results: dict[int, Episode], out: Path, plant: str) -> list[str]:
    """Fig 5 (trajectories per N_p) and Fig 6 (distance, yaw difference, thrust, moment)."""
    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    for n_p, ep in results.items():
        ax.plot(*ep.states[:, 0, :2].T, label=f"N_p = {n_p}")
    any_ep = next(iter(results.values()))
    ax.plot(*any_ep.states[0, 0, :2], "ko", label="start")
    ax.plot(*any_ep.targets[0, 0], "r*", ms=14, label="target")
    _pool_axes(ax, f"Fig 5: fix-point, start yaw -100 deg ({plant})")
    # zoom on the paths (the whole pool hides the early turn where overshoot shows)
    pts = np.vstack([ep.states[:, 0, :2] for ep in results.values()] + [any_ep.targets[0, :1]])
    lo, hi = pts.min(0) - 0.4, pts.max(0) + 0.4
    half = (hi - lo).max() / 2
    mid = (lo + hi) / 2
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.legend(fontsize=8)
    paths = [_save(fig, out / f"fig5_fixpoint_{plant}.png")]
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    for n_p, ep in results.items():
        d, phi = _errors(ep, 0)
        axes[0, 0].plot(ep.t, d, label=f"N_p = {n_p}")
        axes[1, 0].plot(ep.t, phi)
        axes[0, 1].plot(ep.t[1:], ep.actions[:, 0, 0])
        axes[1, 1].plot(ep.t[1:], ep.actions[:, 0, 1])
    for ax, lab in zip(
        axes.flat,
        (
            "distance d_sg (m)",
            "thrust tau_u (N)",
            "yaw difference phi_sg (deg)",
            "moment tau_r (N m)",
        ),
    ):
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[1, 0].set_xlabel("t (s)")
    axes[1, 1].set_xlabel("t (s)")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(f"Fig 6: fix-point motion data ({plant})")
    paths.append(_save(fig, out / f"fig6_fixpoint_data_{plant}.png"))
    return paths


def circle(ep: Episode, out: Path, plant: str) -> list[str]:
    """Fig 7 (trajectory) and Fig 8 (velocities, controls, distance, yaw difference)."""
    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    th = np.linspace(0, 2 * np.pi, 200)
    ax.plot(4 + 2 * np.cos(th), 4 + 2 * np.sin(th), "k--", lw=1, label="target circle")
    ax.plot(*ep.states[:, 0, :2].T, label="PDDPG fish")
    ax.plot(*ep.states[0, 0, :2], "ko", label="start")
    _pool_axes(ax, f"Fig 7: circle following ({plant})")
    ax.legend(fontsize=8)
    paths = [_save(fig, out / f"fig7_circle_{plant}.png")]
    d, phi = _errors(ep, 0)
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    for i, lab in enumerate(("u (m/s)", "v (m/s)", "r (rad/s)")):
        axes[0, 0].plot(ep.t, ep.states[:, 0, 3 + i], label=lab)
    axes[0, 1].plot(ep.t[1:], ep.actions[:, 0, 0], label="tau_u (N)")
    axes[0, 1].plot(ep.t[1:], ep.actions[:, 0, 1], label="tau_r (N m)")
    axes[1, 0].plot(ep.t, d)
    axes[1, 1].plot(ep.t, phi)
    for ax, lab in zip(
        axes.flat, ("velocities", "controls", "distance d_sg (m)", "yaw difference phi_sg (deg)")
    ):
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    axes[0, 1].legend(fontsize=8)
    axes[1, 0].set_xlabel("t (s)")
    axes[1, 1].set_xlabel("t (s)")
    fig.suptitle(f"Fig 8: circle motion data ({plant})")
    paths.append(_save(fig, out / f"fig8_circle_data_{plant}.png"))
    return paths


def _pose_marker(ax, pose: np.ndarray, colour: str, size: float = 0.25) -> None:
    x, y, phi = pose[:3]
    tri = np.array([[size, 0.0], [-size * 0.6, size * 0.35], [-size * 0.6, -size * 0.35]])
    rot = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
    ax.fill(*(tri @ rot.T + [x, y]).T, color=colour, alpha=0.8)


def square(results: dict[str, Episode], out: Path, plant: str) -> list[str]:
    """Fig 9 (snapshot sequence), Fig 10 (d_sg, phi_sg of the followers), Fig 11 (controls)."""
    colours = {
        "pddpg": "tab:blue",
        "pddpg_paper": "tab:cyan",
        "nmpc": "tab:green",
        "los": "tab:red",
        "selector": "tab:purple",
    }
    fig, ax = plt.subplots(figsize=(6, 6))
    lead = next(iter(results.values()))
    ax.plot(*lead.states[:, 0, :2].T, color="tab:orange", label="leader (PDDPG)")
    for name, ep in results.items():
        ax.plot(
            *ep.states[:, 1, :2].T, color=colours.get(name, "k"), lw=1, label=f"follower ({name})"
        )
        for k in range(0, len(ep.t), 50):
            _pose_marker(ax, ep.states[k, 1], colours.get(name, "k"))
    for k in range(0, len(lead.t), 50):
        _pose_marker(ax, lead.states[k, 0], "tab:orange")
        ax.annotate(f"{lead.t[k]:.0f}s", lead.states[k, 0, :2] + 0.15, fontsize=7)
    _pool_axes(ax, f"Fig 9: square school snapshots every 5 s ({plant})")
    ax.legend(fontsize=8, loc="center")
    paths = [_save(fig, out / f"fig9_square_{plant}.png")]
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for name, ep in results.items():
        d, phi = _errors(ep, 1)
        axes[0].plot(ep.t, d, color=colours.get(name, "k"), label=name)
        axes[1].plot(ep.t, phi, color=colours.get(name, "k"), label=name)
    for ax, lab in zip(axes, ("d_sg (m)", "phi_sg (deg)")):
        ax.axvspan(*SQUARE_WINDOW_S, color="grey", alpha=0.15)
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[1].set_xlabel("t (s)  (shaded: the RMSE/MAE window)")
    fig.suptitle(f"Fig 10: followers' distance and yaw difference ({plant})")
    paths.append(_save(fig, out / f"fig10_square_errors_{plant}.png"))
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for name, ep in results.items():
        axes[0].plot(ep.t[1:], ep.actions[:, 1, 0], color=colours.get(name, "k"), label=name)
        axes[1].plot(ep.t[1:], ep.actions[:, 1, 1], color=colours.get(name, "k"), label=name)
    axes[0].set_ylabel("tau_u (N)")
    axes[1].set_ylabel("tau_r (N m)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[1].set_xlabel("t (s)")
    fig.suptitle(f"Fig 11: followers' control quantities ({plant})")
    paths.append(_save(fig, out / f"fig11_square_controls_{plant}.png"))
    return paths
