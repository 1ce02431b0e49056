"""Figures: steady cable profiles (more plots arrive with the simulation)."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot_profiles(results, labels, path: str | Path, title: str = "") -> Path:
    """Cable profiles in the vertical plane of the tow: layback (m) vs depth (m, down)."""
    fig, ax = plt.subplots(figsize=(7, 5))
    for res, label in zip(results, labels, strict=True):
        u = res.velocity[:2] / max(np.linalg.norm(res.velocity[:2]), 1e-12)
        if np.linalg.norm(res.velocity[:2]) == 0:
            u = np.array([1.0, 0.0])
        aft = -(res.nodes[:, :2] - res.tow_point[:2]) @ u
        (line,) = ax.plot(aft, res.nodes[:, 2], ".-", label=label)
        body_aft = -(res.body_position[:2] - res.tow_point[:2]) @ u
        ax.plot(body_aft, res.body_position[2], "s", color=line.get_color(), ms=8)
    ax.set_xlabel("distance astern of the tow point [m]")
    ax.set_ylabel("depth [m]")
    ax.invert_yaxis()
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend()
    ax.set_title(title or "steady cable profile (squares: body)")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
