"""PNG of a packed bin from an episode record (matplotlib, Agg backend, imported lazily)."""

from __future__ import annotations

from pathlib import Path

from step_sim.files import save_figure

# face -> colour, so the picture shows the grasp mix at a glance
FACE_COLORS = {
    "top": "#4C72B0",
    "front": "#55A868",
    "back": "#C44E52",
    "left": "#DD8452",
    "right": "#8172B3",
}


def render_record_png(rec: dict, path: str | Path, title: str | None = None) -> Path:
    """Draw every placement of ``rec`` as a box, coloured by its grasped face."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    L, W, H = rec["bin_size"]
    fig = plt.figure(figsize=(6, 6))
    ax = fig.add_subplot(projection="3d")
    for p in rec["placements"]:
        (x, y, z), (sx, sy, sz) = p["position"], p["size"]
        ax.bar3d(
            x,
            y,
            z,
            sx,
            sy,
            sz,
            color=FACE_COLORS[p["face"]],
            edgecolor="k",
            linewidth=0.3,
            alpha=0.9,
            shade=True,
        )
    ax.set_xlim(0, L)
    ax.set_ylim(0, W)
    ax.set_zlim(0, H)
    ax.set_box_aspect((L, W, H))
    ax.set_xlabel("x (L)")
    ax.set_ylabel("y (W)")
    ax.set_zlabel("z")
    ax.set_title(
        title
        or f"{rec['policy']} k={rec['buffer_size']} seed={rec['seed']}: "
        f"util {100 * rec['utilization']:.1f}%, time {rec['total_time']:.1f}"
    )
    ax.legend(
        handles=[Patch(color=c, label=f) for f, c in FACE_COLORS.items()],
        loc="upper left",
        fontsize=8,
    )
    out = save_figure(fig, path, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return out
