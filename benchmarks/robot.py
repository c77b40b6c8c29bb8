"""Robot figures: study task timing, render time, IK beside pybullet's, pick-and-place (nominal and jittered)."""

from __future__ import annotations

import statistics
import tempfile
import time
from collections.abc import Callable

import numpy as np
import pinocchio as pin

from nlrp_repl.engine import Session

TRIALS = 50
JITTER_SEEDS = range(1, 21)
"""Scenes perturbed from these seeds (`--jitter`): each object put in the box once from where it stands."""
OUTCOME_SEEDS = range(1, 11)
STUDY_TASK = "put the teddy bear in the box then put the water bottle in the box"
KINDS = ("TeddyBear", "Bottle", "Cup", "Book", "Scissors")


def _study_task(session: Session) -> tuple[float, float, bool]:
    session.reset()
    t = time.perf_counter()
    reply = session.handle(STUDY_TASK)
    wall = time.perf_counter() - t
    objects = session.world()["objects"]
    ok = reply.status == "done" and objects["TeddyBear"]["in"] == "Box" and objects["Bottle"]["in"] == "Box"
    return wall, reply.sim_time_s, ok


def _ik_comparison(session: Session, n: int = 200) -> dict[str, list[float]]:
    robot = session.robot
    sim, kin, p = robot.sim, robot.kin, robot.sim.p
    rng = np.random.default_rng(2026)
    home = sim.named_pose("home")
    state = sim.save()
    out: dict[str, list[float]] = {"pin_err": [], "pin_t": [], "pb_err": [], "pb_t": []}
    targets = 0
    while targets < n:
        q = np.clip(home + rng.normal(0, 0.5, 7), kin.lower, kin.upper)  # a reachable target: FK of a random q
        pose = kin.fk(q)
        if pose.translation[2] < 0.05:
            continue
        targets += 1
        t = time.perf_counter()
        result = kin.ik(pose.translation, pose.rotation, home)
        out["pin_t"].append((time.perf_counter() - t) * 1000)
        out["pin_err"].append(float(np.linalg.norm(kin.fk(result.q).translation - pose.translation)) * 1000)
        sim.reset_arm(home)
        quat = [float(v) for v in pin.Quaternion(pose.rotation).coeffs()]  # x, y, z, w: pybullet's order too
        t = time.perf_counter()
        sol = p.calculateInverseKinematics(
            sim.robot,
            sim.tcp_link,
            list(pose.translation),
            quat,
            lowerLimits=list(kin.lower),
            upperLimits=list(kin.upper),
            jointRanges=list(kin.upper - kin.lower),
            restPoses=list(home),
            maxNumIterations=200,
            residualThreshold=1e-5,
        )
        out["pb_t"].append((time.perf_counter() - t) * 1000)
        out["pb_err"].append(float(np.linalg.norm(kin.fk(np.array(sol[:7])).translation - pose.translation)) * 1000)
    sim.restore(state)
    sim.forget(state)
    return out


def random_placement(session: Session, key: str, rng: np.random.Generator) -> None:
    """Put `key` at a random free, reachable spot on the table with a random yaw."""
    sim = session.robot.sim
    others = [sim.object_state(k) for k in sim.object_keys() if k != key]
    for _ in range(200):
        x, y = rng.uniform(0.3, 0.7), rng.uniform(-0.3, 0.35)
        if all(
            not (o.aabb_min[0] - 0.07 < x < o.aabb_max[0] + 0.07 and o.aabb_min[1] - 0.07 < y < o.aabb_max[1] + 0.07)
            for o in others
        ):
            sim.move_object(key, (x, y), rng.uniform(-180, 180))
            sim.step(60)
            return
    raise RuntimeError(f"no free spot for {key}")


def _put_in_the_box(session: Session, key: str, failures: list[str] | None, where: str = "") -> bool:
    reply = session.handle(f"put the {key} in the box" if key != "TeddyBear" else "put the teddy bear in the box")
    success = reply.status == "done" and session.world()["objects"][key]["in"] == "Box"
    if not success and failures is not None:
        f = session.robot.sim.footprint(key)
        failures.append(f"{key}{where} at {np.round(f.center[:2], 3).tolist()}: {reply.status} {reply.reason or ''}")
    return success


def pick_and_place(
    session: Session, trials: int, seed: int = 7, failures: list[str] | None = None
) -> dict[str, tuple[int, int]]:
    """For each graspable object: successes out of `trials` seeded random placements, put into the box."""
    rng = np.random.default_rng(seed)
    results: dict[str, tuple[int, int]] = {}
    for key in KINDS:
        ok = 0
        for _ in range(trials):
            session.reset()
            session.antecedent.key = session.antecedent.name = None
            random_placement(session, key, rng)
            ok += int(_put_in_the_box(session, key, failures))
        results[key] = (ok, trials)
    return results


def pick_and_place_jittered(
    home: str, seeds: range = JITTER_SEEDS, failures: list[str] | None = None
) -> dict[str, tuple[int, int]]:
    """For each graspable object: successes putting it in the box from where it stands, one scene per seed."""
    ok = dict.fromkeys(KINDS, 0)
    for seed in seeds:
        session = Session(home, jitter=seed)
        try:
            for key in KINDS:
                session.reset()
                session.antecedent.key = session.antecedent.name = None
                ok[key] += int(_put_in_the_box(session, key, failures, f" (jitter {seed})"))
        finally:
            session.close()
    return {key: (n, len(seeds)) for key, n in ok.items()}


def outcomes_jittered(home: str, seeds: range = OUTCOME_SEEDS, failures: list[str] | None = None) -> tuple[int, int]:
    """Issue 11's check: per seed, the study task (two outcomes), the cup on the book, the scissors held."""
    ok = total = 0
    for seed in seeds:
        session = Session(home, jitter=seed)
        try:
            checks = []
            reply = session.handle(STUDY_TASK)
            objects = session.world()["objects"]
            checks += [("TeddyBear in Box", objects["TeddyBear"]["in"] == "Box", reply)]
            checks += [("Bottle in Box", objects["Bottle"]["in"] == "Box", reply)]
            session.reset()
            reply = session.handle("put the cup on the book")
            checks += [("Cup on Book", session.world()["objects"]["Cup"]["on"] == "Book", reply)]
            session.reset()
            reply = session.handle("grab the scissors")
            checks += [("holding Scissors", session.world()["holding"] == "Scissors", reply)]
        finally:
            session.close()
        for what, good, reply in checks:
            ok, total = ok + int(good), total + 1
            if not good and failures is not None:
                failures.append(f"{what} (jitter {seed}): {reply.status} {reply.reason or ''}")
    return ok, total


def _per_kind(results: dict[str, tuple[int, int]], aim: float = 0.98) -> str:
    """'teddy 19/20, bottle 20/20 ...', a kind under the aim in bold (missed)."""
    parts = []
    for key, (ok, n) in results.items():
        text = f"{key} {ok}/{n}"
        parts.append(f"**{text}** (missed)" if ok < aim * n else text)
    total_ok, total = sum(v[0] for v in results.values()), sum(v[1] for v in results.values())
    return f"{', '.join(parts)}: {total_ok}/{total} = {100 * total_ok / total:.1f} %"


def run(
    trials: int = TRIALS, seeds: range = JITTER_SEEDS, outcome_seeds: range = OUTCOME_SEEDS
) -> list[tuple[str, str]]:
    failures: list[str] = []
    with tempfile.TemporaryDirectory() as home:
        session = Session(home)
        try:
            t = time.perf_counter()
            session.world()
            build = time.perf_counter() - t
            runs = [_study_task(session) for _ in range(3)]
            wall = statistics.median(r[0] for r in runs)
            sim_time = statistics.median(r[1] for r in runs)
            frames_t = []
            for _ in range(10):
                for cam in session.robot.scene.cameras.values():
                    from nlrp_repl.robot.cameras import render

                    t = time.perf_counter()
                    render(session.robot.sim, cam)
                    frames_t.append((time.perf_counter() - t) * 1000)
            ik = _ik_comparison(session)
            pp = pick_and_place(session, trials, failures=failures)
        finally:
            session.close()
        jittered = pick_and_place_jittered(home, seeds, failures)
        outcomes = outcomes_jittered(home, outcome_seeds, failures)
    total_ok = sum(v[0] for v in pp.values())
    total = sum(v[1] for v in pp.values())
    rows = [
        ("world build (sim + Panda + scene)", f"{build:.2f} s"),
        (
            "study task (one sentence), wall",
            f"{wall:.2f} s for {sim_time:.1f} s simulated; {sum(r[2] for r in runs)}/3 ended with both in the box",
        ),
        ("simulation real-time factor (study task)", f"{sim_time / wall:.1f}× real time (planning included)"),
        (
            "render per snapshot (320×240, TinyRenderer)",
            f"median {statistics.median(frames_t):.1f} ms, max {max(frames_t):.1f} ms",
        ),
        (
            "IK, Pinocchio DLS (200 targets)",
            f"error median {statistics.median(ik['pin_err']):.4f} mm, max {max(ik['pin_err']):.4f} mm; "
            f"time median {statistics.median(ik['pin_t']):.3f} ms, max {max(ik['pin_t']):.2f} ms",
        ),
        (
            "IK, pybullet calculateInverseKinematics",
            f"error median {statistics.median(ik['pb_err']):.4f} mm, max {max(ik['pb_err']):.3f} mm; "
            f"time median {statistics.median(ik['pb_t']):.3f} ms, max {max(ik['pb_t']):.2f} ms",
        ),
        (
            "IK ratio (pybullet / Pinocchio)",
            f"error ×{statistics.median(ik['pb_err']) / max(statistics.median(ik['pin_err']), 1e-9):.0f} (median), "
            f"time ×{statistics.median(ik['pb_t']) / statistics.median(ik['pin_t']):.2f}"
            " (aim: ≥10× more accurate, no slower)",
        ),
    ]
    for key, (ok, n) in pp.items():
        rows.append((f"pick-and-place {key} → box", f"{ok}/{n} = {100 * ok / n:.0f} %"))
    rows.append(("pick-and-place, all objects", f"{total_ok}/{total} = {100 * total_ok / total:.1f} % (aim ≥ 98 %)"))
    rows.append(("pick-and-place, nominal scene, random spots", _per_kind(pp)))
    rows.append((f"pick-and-place, jittered scenes ({len(seeds)} seeds)", _per_kind(jittered)))
    ok, n = outcomes
    rows.append(
        (
            f"study task + cup on book + grab scissors, {len(outcome_seeds)} jittered seeds",
            f"{ok}/{n} outcomes (aim ≥ {n - n // 40}/{n})",
        )
    )
    rows.extend(("  failed", f) for f in failures)
    return rows


# -- issue 15's worlds: blocks and bowls, stacking, the drawer ----------------------------------------------

WORLD_SEEDS = range(1, 11)
BOWL_PUTS = (
    ("RedBlock", "red", "PinkBowl", "pink"),
    ("YellowBlock", "yellow", "CyanBowl", "cyan"),
    ("GreenBlock", "green", "WhiteBowl", "white"),
)


Objects = dict[str, dict[str, object]]


def _outcome(
    session: Session, text: str, good: Callable[[Objects], bool], what: str, where: str, tally: dict[str, list[int]]
) -> str | None:
    """Say `text`; count whether it was done and the world is as `good` says; why not, if not."""
    reply = session.handle(text)
    ok = reply.status == "done" and good(session.world()["objects"])
    counts = tally.setdefault(what, [0, 0])
    counts[0] += int(ok)
    counts[1] += 1
    return None if ok else f"{what} ({where}): '{text}': {reply.status} {reply.reason or ''}"


def _is_in(key: str, container: str) -> Callable[[Objects], bool]:
    return lambda o: o[key]["in"] == container


def blocks_outcomes(home: str, perception: str, seed: int, tally: dict[str, list[int]], failures: list[str]) -> None:
    """One jittered blocks scene: a block into each bowl, two stacked, a tower of three, all six into the white
    bowl (each from the start)."""
    session = Session(home, scene="blocks", perception=perception, jitter=seed)
    where = f"blocks, jitter {seed}, {perception}"
    checks: list[tuple[str, str, Callable[[Objects], bool]]] = [
        ("block in a bowl", f"put the {colour} block in the {bowl_colour} bowl", _is_in(block, bowl))
        for block, colour, bowl, bowl_colour in BOWL_PUTS
    ]
    checks.append(("stack two", "stack the blue block on the red block", lambda o: o["BlueBlock"]["on"] == "RedBlock"))
    checks.append(
        (
            "stack three",
            "build a tower of the red, green and blue blocks",
            lambda o: o["GreenBlock"]["on"] == "RedBlock" and o["BlueBlock"]["on"] == "GreenBlock",
        )
    )
    blocks = ("RedBlock", "GreenBlock", "BlueBlock", "YellowBlock", "OrangeBlock", "PurpleBlock")
    checks.append(
        (
            "all six blocks in the white bowl",
            "put all the blocks in the white bowl",
            lambda o: all(o[k]["in"] == "WhiteBowl" for k in blocks),
        )
    )
    try:
        for what, text, good in checks:
            session.reset()
            failures.extend(f for f in [_outcome(session, text, good, what, where, tally)] if f)
    finally:
        session.close()


def _open_share(o: Objects) -> float:
    return float(o["Drawer"]["open"])  # type: ignore[arg-type]


def kitchen_outcomes(home: str, perception: str, seed: int, tally: dict[str, list[int]], failures: list[str]) -> None:
    """One jittered kitchen: open the drawer, close it; open it and put the block in, then the mug."""
    session = Session(home, scene="kitchen", perception=perception, jitter=seed)
    where = f"kitchen, jitter {seed}, {perception}"
    try:
        for then in ("close", "put"):
            session.reset()
            failure = _outcome(session, "open the drawer", lambda o: _open_share(o) > 0.95, "drawer open", where, tally)
            if failure:
                failures.append(failure)
                continue
            if then == "close":
                steps = [("drawer close", "close the drawer", lambda o: _open_share(o) < 0.05)]
            else:
                steps = [
                    ("put in the drawer", "put the block in the drawer", lambda o: o["Block"]["in"] == "Drawer"),
                    ("put in the drawer", "put the mug in the drawer", lambda o: o["Mug"]["in"] == "Drawer"),
                ]
            for what, text, good in steps:
                failures.extend(f for f in [_outcome(session, text, good, what, where, tally)] if f)
    finally:
        session.close()


def worlds(perception: str = "oracle", seeds: range = WORLD_SEEDS) -> list[tuple[str, str]]:
    """Issue 15's outcomes over jittered seeds, from one perception backend ("oracle" or "net")."""
    tally: dict[str, list[int]] = {}
    failures: list[str] = []
    t = time.perf_counter()
    with tempfile.TemporaryDirectory() as home:
        for seed in seeds:
            blocks_outcomes(home, perception, seed, tally, failures)
            kitchen_outcomes(home, perception, seed, tally, failures)
    wall = time.perf_counter() - t
    aims = {"block in a bowl": 0.98, "stack two": 0.95, "stack three": 0.90}
    rows = []
    for what, (ok, n) in tally.items():
        aim = aims.get(what, 0.95)
        mark = "" if ok >= aim * n else " (missed)"
        rows.append((f"{what}, {perception}, {len(seeds)} jittered seeds", f"{ok}/{n}{mark} (aim ≥ {aim:.0%})"))
    rows.append((f"worlds benchmark wall time ({perception})", f"{wall:.0f} s"))
    rows.extend(("  failed", f) for f in failures)
    return rows
