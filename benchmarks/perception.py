"""Perception figures: per-class IoU of the net beside the oracle on 100 fresh randomised scenes, object
localisation error from mask + depth, inference time (the ONNX file in OpenCV beside the torch checkpoint),
grasp success with each backend, and what the default install brings (no torch).

Each scene the net was trained on is measured (its card's list), from seeds neither training nor validation used
(see SEED).  `python -m benchmarks.perception iou inference install` prints only those rows; `python -m
benchmarks.perception compare OTHER.onnx` the shipped segmenter's IoU beside another's on the same frames.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from benchmarks.robot import pick_and_place
from nlrp_repl.engine import Session
from nlrp_repl.grounding import colour_name
from nlrp_repl.lexicon import load_lexicon
from nlrp_repl.perception import Perception
from nlrp_repl.perception.dataset import Randomiser, iou_per_class
from nlrp_repl.perception.locate import heights, on_the_table
from nlrp_repl.perception.segmenters import CHECKPOINT, ROBOT_CLASS, NetSegmenter
from nlrp_repl.scene import load_scene

SCENES = 100
HAND_SCENES = 40
SEED = 5000
"""Randomiser seed of the benchmark scenes (scene i: SEED + 10 i, its hand camera + 1): training used seeds
0 + i, validation 1000 + i."""
GRASP_TRIALS = 20
INFERENCE_IMAGES = 40
"""Images (bird's-eye and hand camera, alternating) each runtime segments, the same for both."""
REPO = Path(__file__).resolve().parent.parent


def segmentation_figures(
    scene: str = "tabletop", n: int = SCENES, seed: int = SEED, hand_share: float = 0.0, net: NetSegmenter | None = None
) -> dict[str, object]:
    """IoU per class (the net's labels after the depth's correction; its regions judged whole), localisation
    errors [mm] (all sightings, and those not cut off or partly hidden), inference times [ms] over n fresh scenes, and
    how often grounding names the colour of an object whose name says it ("RedBlock": Red) from the net's mask."""
    spec = load_scene(scene)
    net = (net or NetSegmenter()).seeing(sorted({o.of for o in spec.objects}))
    randomiser = Randomiser(spec, seed, classes=net.classes, hand_share=hand_share)
    of = {o.key: o.of for o in spec.objects}
    lexicon, _ = load_lexicon(None)
    backends = {"net": Perception(net), "oracle": Perception(randomiser.oracle)}
    predicted, corrected, truth, infer_ms = [], [], [], []
    errors: dict[str, list[float]] = {"net": [], "oracle": [], "net whole": [], "oracle whole": []}
    found = {"net": 0, "oracle": 0}
    colours = [0, 0]
    objects = 0
    try:
        for example in randomiser.examples(n):
            predicted.append(net.first_look(example.frame)[1])  # the net alone, the depth's correction made
            t = time.perf_counter()
            labels, _ = net.segment(example.frame)
            infer_ms.append((time.perf_counter() - t) * 1000)
            corrected.append(on_the_table(example.frame, labels, net.classes))
            truth.append(example.labels)
            bodies = example.frame.segmentation
            visible = [k for k in randomiser.keys if (bodies == randomiser.sim.bodies[k]).sum() >= 40]
            objects += len(visible)
            for name, perception in backends.items():
                seen = perception.look(example.frame)
                for key in visible:
                    true = randomiser.sim.footprint(key).center[:2]
                    mine = sorted(seen.of(of[key]), key=lambda d: float(np.linalg.norm(d.center[:2] - true)))
                    if not mine:
                        continue
                    found[name] += 1
                    error = float(np.linalg.norm(mine[0].center[:2] - true)) * 1000
                    errors[name].append(error)
                    if mine[0].graspable:
                        errors[f"{name} whole"].append(error)
                    said = key.removesuffix(of[key])
                    if name == "net" and key != of[key] and said in lexicon.category("attributes"):
                        colours[1] += 1
                        colours[0] += colour_name(example.frame.rgb[mine[0].pixels].mean(axis=0), lexicon) == said
    finally:
        randomiser.close()
    kinds = {"background", ROBOT_CLASS, *of.values()}
    shown = [i for i, c in enumerate(net.classes) if c in kinds]
    iou = iou_per_class(np.stack(predicted), np.stack(truth), len(net.classes))
    iou_corrected = iou_per_class(np.stack(corrected), np.stack(truth), len(net.classes))
    return {
        "classes": [net.classes[i] for i in shown],
        "iou": [iou[i] for i in shown],
        "iou_corrected": [iou_corrected[i] for i in shown],
        "infer_ms": infer_ms,
        "errors": errors,
        "found": found,
        "objects": objects,
        "colours": tuple(colours),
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


def inference_rows(n: int = INFERENCE_IMAGES, seed: int = SEED + 7) -> list[tuple[str, str]]:
    """Per-image time of what `net` runs (ONNX in OpenCV's DNN module: heights, input, forward pass, prior
    correction; then the regions judged whole) beside the torch checkpoint it was exported from, on the same
    images; and how far the net's two runtimes differ.

    Each runtime goes through all the images in one block (after one image to warm up): interleaved image by
    image, each one's idle worker threads, still spinning, slowed the other down 2-3×.
    """
    import cv2
    import torch

    from nlrp_repl.perception import net as torch_net

    onnx = NetSegmenter(whole=False)  # the net alone, as torch runs it (no depth correction)
    judged = NetSegmenter().seeing(sorted({o.of for o in load_scene("tabletop").objects}))
    model, card = torch_net.load(CHECKPOINT)
    weights = card.get("class_weights")
    frames = []
    for share in (0.0, 1.0):
        randomiser = Randomiser(load_scene("tabletop"), seed + int(share), hand_share=share)
        try:
            frames += [e.frame for e in randomiser.examples(n // 2)]
        finally:
            randomiser.close()
    runtimes = {
        "ONNX in OpenCV DNN": lambda frame: onnx.net.predict(frame.rgb, heights(frame)),
        "torch": lambda frame: torch_net.predict(model, frame.rgb, heights(frame), weights),
        "ONNX, then its regions judged whole": judged.segment,
    }
    times: dict[str, list[float]] = {}
    outputs: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    for name, segment in runtimes.items():
        segment(frames[0])
        times[name], outputs[name] = [], []
        for frame in frames:
            t = time.perf_counter()
            outputs[name].append(segment(frame))
            times[name].append((time.perf_counter() - t) * 1000)
    onnx_out, torch_out = outputs["ONNX in OpenCV DNN"], outputs["torch"]
    differing = sum(int((a[0] != b[0]).sum()) for a, b in zip(onnx_out, torch_out, strict=True))
    prob_diff = max(float(np.abs(a[1] - b[1]).max()) for a, b in zip(onnx_out, torch_out, strict=True))
    score_diff = 0.0
    for frame in frames:
        h = heights(frame)
        difference = onnx.net.scores(frame.rgb, h) - torch_net.scores(model, frame.rgb, h)
        score_diff = max(score_diff, float(np.abs(difference).max()))
    threads = f"OpenCV {cv2.getNumThreads()} threads, torch {torch.get_num_threads()}"
    timing = "; ".join(f"{k}: median {statistics.median(v):.1f} ms, max {max(v):.1f}" for k, v in times.items())
    return [
        ("net inference per image, 320x240 (aim <= 50 ms)", f"{timing} ({len(frames)} images each; {threads})"),
        (
            "net ONNX vs torch, same images",
            f"scores max abs difference {score_diff:.1e}, probabilities {prob_diff:.1e}; "
            f"labels differ at {differing} of {sum(a[0].size for a in onnx_out)} pixels",
        ),
    ]


def install_rows() -> list[tuple[str, str]]:
    """What a fresh default install (no extras) resolves to, from pip's dry-run report (needs the registry)."""
    pip = [sys.executable, "-m", "pip", "install", "--dry-run", "--ignore-installed", "-q", "--report", "-"]
    done = subprocess.run(
        [*pip, "-c", "constraints.txt", "."],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=600,
    )
    if done.returncode != 0:
        return [("default install (pip --dry-run)", f"could not resolve: {done.stderr.strip()[-200:]}")]
    names = sorted(item["metadata"]["name"].lower() for item in json.loads(done.stdout)["install"])
    heavy = [n for n in names if n in ("torch", "onnx") or n.startswith(("nvidia-", "triton"))]
    return [
        (
            "default install (pip --dry-run --report)",
            f"{len(names)} packages; torch, onnx, CUDA: {', '.join(heavy) if heavy else 'none'}",
        )
    ]


def iou_rows(model: Path | None = None, scenes: int = SCENES, hand_scenes: int = HAND_SCENES) -> list[tuple[str, str]]:
    """Per scene the net was trained on: IoU per class, bird's-eye and hand camera, localisation, colours named."""
    rows = []
    ms: list[float] = []
    net = NetSegmenter(model) if model else NetSegmenter()
    for i, scene in enumerate(net.card.get("scenes", ["tabletop"])):
        views = (("bird's-eye", scenes, 0.0), ("hand camera at the viewing pose", hand_scenes, 1.0))
        for view, n, share in views:
            seg = segmentation_figures(scene, n, SEED + 10 * i + int(share), share, net)
            where = f"{scene}, {view}"
            rows.append((f"{where}: scenes (fresh seeds, never trained on)", f"{n}, {seg['objects']} visible objects"))
            classes: list[str] = seg["classes"]  # type: ignore[assignment]
            for name, raw, fixed in zip(classes, seg["iou"], seg["iou_corrected"], strict=True):  # type: ignore[call-overload]
                rows.append((f"{where}: IoU {name} (aim >= 0.90)", f"{fixed:.3f} judged whole, {raw:.3f} net alone"))
            errors: dict[str, list[float]] = seg["errors"]  # type: ignore[assignment]
            found: dict[str, int] = seg["found"]  # type: ignore[assignment]
            for name in ("net", "oracle"):
                e, whole = errors[name], errors[f"{name} whole"]
                rows.append(
                    (
                        f"{where}: localisation error, {name} masks (aim <= 5 mm)",
                        f"median {statistics.median(e):.1f} mm, p95 {np.percentile(e, 95):.1f} mm; "
                        f"found {found[name]}/{seg['objects']}; seen whole: median {statistics.median(whole):.1f} mm "
                        f"({len(whole)})",
                    )
                )
            right, named = seg["colours"]  # type: ignore[misc]
            if named:
                rows.append(
                    (f"{where}: colour named from the net's mask", f"{right}/{named} = {100 * right / named:.1f} %")
                )
            ms += seg["infer_ms"]  # type: ignore[arg-type]
    rows.append(("net inference in the IoU runs, 320x240", f"median {statistics.median(ms):.1f} ms, max {max(ms):.1f}"))
    return rows


def compare_rows(other: Path, scenes: int = SCENES, hand_scenes: int = HAND_SCENES) -> list[tuple[str, str]]:
    """IoU per class, judged whole, of the shipped net and classifier beside another pair (OTHER.onnx and the
    .regions.json beside it) on the same frames of the benchmark's scenes: how a retrained segmenter compares."""
    rows = []
    shipped = NetSegmenter()
    for i, scene in enumerate(shipped.card.get("scenes", ["tabletop"])):
        spec = load_scene(scene)
        kinds = sorted({o.of for o in spec.objects})
        pair = (shipped.seeing(kinds), NetSegmenter(other).seeing(kinds))
        if pair[1].classes != pair[0].classes:
            raise SystemExit(f"{other} tells apart {pair[1].classes}, the shipped net {pair[0].classes}")
        for view, n, share in (("bird's-eye", scenes, 0.0), ("hand camera", hand_scenes, 1.0)):
            randomiser = Randomiser(spec, SEED + 10 * i + int(share), classes=shipped.classes, hand_share=share)
            labels: tuple[list[np.ndarray], list[np.ndarray]] = ([], [])
            truth = []
            try:
                for example in randomiser.examples(n):
                    truth.append(example.labels)
                    for segmenter, out in zip(pair, labels, strict=True):
                        out.append(segmenter.segment(example.frame)[0])
            finally:
                randomiser.close()
            ious = [iou_per_class(np.stack(x), np.stack(truth), len(shipped.classes)) for x in labels]
            rows += [
                (f"{scene}, {view}: IoU {name}, shipped / {other.name}", f"{ious[0][k]:.3f} / {ious[1][k]:.3f}")
                for k, name in enumerate(shipped.classes)
                if name in kinds
            ]
    return rows


def run() -> list[tuple[str, str]]:
    rows = iou_rows()
    rows += inference_rows()
    rows += install_rows()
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


if __name__ == "__main__":
    PARTS = {"iou": iou_rows, "inference": inference_rows, "install": install_rows, "all": run}
    ARGS = sys.argv[1:] or ["all"]
    if ARGS[0] == "compare":  # python -m benchmarks.perception compare OTHER.onnx
        ARGS, PARTS = ["compare"], {"compare": lambda: compare_rows(Path(sys.argv[2]))}
    for part in ARGS:
        for label, value in PARTS[part]():
            print(f"  {label:42} {value}")
