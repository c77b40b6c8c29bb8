"""Perception figures: per-class IoU of the net beside the oracle on 100 fresh randomised scenes, object
localisation error from mask + depth, inference time, and grasp success with each backend.

The scenes come from a seed neither training nor validation used (see SEED).
"""

from __future__ import annotations

import statistics
import tempfile
import time

import numpy as np

from benchmarks.robot import pick_and_place
from nlrp_repl.engine import Session
from nlrp_repl.perception import Perception
from nlrp_repl.perception.dataset import Randomiser
from nlrp_repl.perception.segmenters import NetSegmenter
from nlrp_repl.perception.train import iou_per_class
from nlrp_repl.scene import load_scene

SCENES = 100
SEED = 5000
"""Randomiser seed of the benchmark scenes: training used seed 0, validation seed 1000 (1 × 1000)."""
GRASP_TRIALS = 20


def segmentation_figures(n: int = SCENES, seed: int = SEED) -> dict[str, object]:
    """IoU per class, localisation errors [mm] and inference times [ms] over n fresh scenes."""
    randomiser = Randomiser(load_scene("tabletop"), seed)
    net = NetSegmenter()
    if net.classes != randomiser.classes:
        raise SystemExit(f"the checkpoint's classes {net.classes} are not the scene's {randomiser.classes}")
    backends = {"net": Perception(net), "oracle": Perception(randomiser.oracle)}
    predicted, truth, infer_ms = [], [], []
    errors: dict[str, list[float]] = {"net": [], "oracle": []}
    found = {"net": 0, "oracle": 0}
    objects = 0
    try:
        for example in randomiser.examples(n):
            t = time.perf_counter()
            labels, _ = net.segment(example.frame)
            infer_ms.append((time.perf_counter() - t) * 1000)
            predicted.append(labels)
            truth.append(example.labels)
            visible = [k for k in randomiser.keys if (example.labels == randomiser.classes.index(k)).sum() >= 40]
            objects += len(visible)
            for name, perception in backends.items():
                seen = perception.look(example.frame)
                for key in visible:
                    mine = seen.of(key)
                    if not mine:
                        continue
                    found[name] += 1
                    true = randomiser.sim.footprint(key).center[:2]
                    errors[name].append(float(np.linalg.norm(mine[0].center[:2] - true)) * 1000)
    finally:
        randomiser.close()
    ious = iou_per_class(np.stack(predicted), np.stack(truth), len(net.classes))
    return {
        "classes": net.classes,
        "iou": ious,
        "infer_ms": infer_ms,
        "errors": errors,
        "found": found,
        "objects": objects,
    }


def grasp_figures(trials: int = GRASP_TRIALS) -> dict[str, dict[str, tuple[int, int]]]:
    """Pick-and-place successes per object kind, the same seeded placements with each backend."""
    out = {}
    for name in ("net", "oracle"):
        with tempfile.TemporaryDirectory() as home:
            session = Session(home, perception=name)
            try:
                out[name] = pick_and_place(session, trials, seed=11)
            finally:
                session.close()
    return out


def run() -> list[tuple[str, str]]:
    seg = segmentation_figures()
    rows = [("scenes (fresh seeds, never trained on)", f"{SCENES}, {seg['objects']} visible objects")]
    classes: list[str] = seg["classes"]  # type: ignore[assignment]
    for name, iou in zip(classes, seg["iou"], strict=True):  # type: ignore[call-overload]
        rows.append((f"IoU {name} (aim >= 0.90; oracle 1.00)", f"{iou:.3f}"))
    errors: dict[str, list[float]] = seg["errors"]  # type: ignore[assignment]
    found: dict[str, int] = seg["found"]  # type: ignore[assignment]
    for name in ("net", "oracle"):
        e = errors[name]
        rows.append(
            (
                f"localisation error, {name} masks (aim <= 5 mm)",
                f"median {statistics.median(e):.1f} mm, p95 {np.percentile(e, 95):.1f} mm; "
                f"found {found[name]}/{seg['objects']}",
            )
        )
    ms: list[float] = seg["infer_ms"]  # type: ignore[assignment]
    rows.append(("net inference, 320x240 (aim <= 50 ms)", f"median {statistics.median(ms):.1f} ms, max {max(ms):.1f}"))
    grasps = grasp_figures()
    for name, results in grasps.items():
        total = sum(ok for ok, _ in results.values()), sum(n for _, n in results.values())
        detail = ", ".join(f"{k} {ok}/{n}" for k, (ok, n) in results.items())
        rows.append(
            (
                f"put in the box, {name} perception",
                f"{detail}: {total[0]}/{total[1]} = {100 * total[0] / total[1]:.1f} %",
            )
        )
    return rows
