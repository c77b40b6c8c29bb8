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
from nlrp_repl.perception.locate import on_the_table
from nlrp_repl.perception.segmenters import NetSegmenter
from nlrp_repl.perception.train import iou_per_class
from nlrp_repl.scene import load_scene

SCENES = 100
HAND_SCENES = 40
SEED = 5000
"""Randomiser seed of the benchmark scenes: training used seed 0, validation seed 1000 (1 × 1000)."""
GRASP_TRIALS = 20


def segmentation_figures(n: int = SCENES, seed: int = SEED, hand_share: float = 0.0) -> dict[str, object]:
    """IoU per class (the net's labels, and after the depth's correction), localisation errors [mm]
    (all sightings, and those not cut off or partly hidden) and inference times [ms] over n fresh scenes."""
    randomiser = Randomiser(load_scene("tabletop"), seed, hand_share=hand_share)
    net = NetSegmenter()
    if net.classes != randomiser.classes:
        raise SystemExit(f"the checkpoint's classes {net.classes} are not the scene's {randomiser.classes}")
    backends = {"net": Perception(net), "oracle": Perception(randomiser.oracle)}
    predicted, corrected, truth, infer_ms = [], [], [], []
    errors: dict[str, list[float]] = {"net": [], "oracle": [], "net whole": [], "oracle whole": []}
    found = {"net": 0, "oracle": 0}
    objects = 0
    try:
        for example in randomiser.examples(n):
            t = time.perf_counter()
            labels, _ = net.segment(example.frame)
            infer_ms.append((time.perf_counter() - t) * 1000)
            predicted.append(labels)
            corrected.append(on_the_table(example.frame, labels, net.classes))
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
                    error = float(np.linalg.norm(mine[0].center[:2] - true)) * 1000
                    errors[name].append(error)
                    if mine[0].graspable:
                        errors[f"{name} whole"].append(error)
    finally:
        randomiser.close()
    classes = net.classes
    return {
        "classes": classes,
        "iou": iou_per_class(np.stack(predicted), np.stack(truth), len(classes)),
        "iou_corrected": iou_per_class(np.stack(corrected), np.stack(truth), len(classes)),
        "infer_ms": infer_ms,
        "errors": errors,
        "found": found,
        "objects": objects,
    }


def grasp_figures(trials: int = GRASP_TRIALS) -> dict[str, tuple[dict[str, tuple[int, int]], list[str]]]:
    """Pick-and-place successes per object kind, the same seeded placements with each backend; and the failures."""
    out = {}
    for name in ("net", "oracle"):
        with tempfile.TemporaryDirectory() as home:
            session = Session(home, perception=name)
            failures: list[str] = []
            try:
                out[name] = (pick_and_place(session, trials, seed=11, failures=failures), failures)
            finally:
                session.close()
    return out


def run() -> list[tuple[str, str]]:
    rows = []
    ms: list[float] = []
    for view, n, share in (("bird's-eye", SCENES, 0.0), ("hand camera at the viewing pose", HAND_SCENES, 1.0)):
        seg = segmentation_figures(n, SEED + int(share), share)
        rows.append((f"{view}: scenes (fresh seeds, never trained on)", f"{n}, {seg['objects']} visible objects"))
        classes: list[str] = seg["classes"]  # type: ignore[assignment]
        for name, raw, fixed in zip(classes, seg["iou"], seg["iou_corrected"], strict=True):  # type: ignore[call-overload]
            rows.append((f"{view}: IoU {name} (aim >= 0.90; oracle 1.00)", f"{raw:.3f} net, {fixed:.3f} with depth"))
        errors: dict[str, list[float]] = seg["errors"]  # type: ignore[assignment]
        found: dict[str, int] = seg["found"]  # type: ignore[assignment]
        for name in ("net", "oracle"):
            e, whole = errors[name], errors[f"{name} whole"]
            rows.append(
                (
                    f"{view}: localisation error, {name} masks (aim <= 5 mm)",
                    f"median {statistics.median(e):.1f} mm, p95 {np.percentile(e, 95):.1f} mm; "
                    f"found {found[name]}/{seg['objects']}; seen whole: median {statistics.median(whole):.1f} mm "
                    f"({len(whole)})",
                )
            )
        ms += seg["infer_ms"]  # type: ignore[arg-type]
    rows.append(("net inference, 320x240 (aim <= 50 ms)", f"median {statistics.median(ms):.1f} ms, max {max(ms):.1f}"))
    grasps = grasp_figures()
    for name, (results, failures) in grasps.items():
        total = sum(ok for ok, _ in results.values()), sum(n for _, n in results.values())
        detail = ", ".join(f"{k} {ok}/{n}" for k, (ok, n) in results.items())
        rows.append(
            (
                f"put in the box, {name} perception",
                f"{detail}: {total[0]}/{total[1]} = {100 * total[0] / total[1]:.1f} %",
            )
        )
        rows += [(f"  failed, {name}", failure[:200]) for failure in failures]
    return rows
