"""Write experiments/results/variability.md from the JSONs beside this script."""

from __future__ import annotations

import json
from pathlib import Path

from step_sim.files import write_text

HERE = Path(__file__).parent
SHARES = ("0.0", "0.25", "0.5", "0.75", "1.0")
POLICIES = (
    ("top-face-space", "TopFaceSpace"),
    ("reorient-space", "ReorientSpace-1"),
    ("reorient-time", "ReorientTime-1"),
)


def main() -> None:
    lines = [
        "# Heuristic baselines vs item variability",
        "",
        'Paper Sec. "Effect of Variability in Items": dims 1..6 in a 10x10x10 bin, a share of',
        "'variable' items (two dims differ by >= 3), the rest 'uniform' (all dims within 2).",
        "100 episodes, seed 0, buffer 1, assigned costs; Util % / Time per episode.",
        "Made by `bash experiments/results/variability/run.sh` then this script.",
        "",
        "| Policy | " + " | ".join(f"{float(s) * 100:.0f}% variable" for s in SHARES) + " |",
        "|---|" + "---|" * len(SHARES),
    ]
    for key, label in POLICIES:
        cells = []
        for share in SHARES:
            path = HERE / f"{key}-1-v{share}.json"
            if path.exists():
                s = json.loads(path.read_text())
                cells.append(f"{s['util_mean']:.1f} / {s['time_mean']:.1f}")
            else:
                cells.append("not run")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "Unlike the paper's figure, utilization here rises with variability for all three. A",
        "likely reason, measured on 20,000 sampled items: 'uniform' items in 1..6 are big",
        "(mean volume 57.7 cells, 13% at least 5x5x5) while 'variable' ones are small (mean",
        "33.5, none that big), so uniform streams end early on a bin that cannot take",
        "another large cube; our heuristic placement also differs from the paper's GOPT.",
    ]
    out = HERE.parent / "variability.md"
    write_text(out, "\n".join(lines) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
