"""dualcarry's object mechanics against RotorTM's own equations of motion (issue #24): one shared two-robot bar
scenario flown by both for 20 s; the object's position and swing must agree within 2 cm and 1°.

    python benches/rotortm_compare.py --rotortm /path/to/RotorTM [--seconds 20] [--json]
    ROTORTM=/path/to/RotorTM python benches/rotortm_compare.py

RotorTM (github.com/arplaboratory/RotorTM, branch Python/ROS) is read from the given checkout at run time; nothing
of it is in this repository. Its simulator class runs a ROS loop in its constructor, so the bench builds the
object without it, sets the attributes its cable-suspended cooperative EOM reads
(`hybrid_cooperative_rigidbody_pl_transportationEOM`: payload and quadrotors as rigid bodies, taut cables as
constraints, tensions from the constraint), gives the ROS message modules it imports empty stand-ins, and
integrates that EOM with SciPy. Its parameters come from its own configuration files through its own reader
(`read_params.system_setup`): the long wooden bar (`long_bar_wood_payload.yaml`: 0.104 kg, I_xx = I_zz = 0.004053
kg·m²) on two robots with 0.5 m cables (`2_robots_long_bar_payload_0-5m.yaml`), two `snapdragonfly` robots (0.25
kg). One change, made in a temporary copy: the cables attach on the bar's axis (RotorTM's file puts them 9.7 mm
above it), as dualcarry's grip points are.

The scenario: the robots 0.6 m apart, the strings leaning out (the bar "stretched" between them), each robot's
thrust constant and tilted so that the hang at rest would be in equilibrium; the bar starts turned by 10° about the
vertical and swung by 15° about the line through the robots, at rest, the strings taut. Nothing is controlled: both
simulators fly the free motion of robots and bar (the robots swing with it). dualcarry: `_core.ObjectRig` (RATTLE at
5 ms, the simulator's step). RotorTM: its EOM with SciPy's DOP853 at a tight tolerance (the reference; the EOM
evaluated twice per call so that the payload acceleration it caches between calls is the current one), and with its
own loop's settings (RK23 in 10 ms windows, SciPy's default tolerance, the robots put back on their cable spheres
after each window as its loop does) for comparison. Compared every 10 ms: the object's position (its centre of
mass) and its swing (`_core.swing_angles`, the angle from hanging straight below the robots' midpoint).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
import types
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from dualcarry import _core  # noqa: E402

G = 9.81
DISTANCE = 0.6  # m between the robots
SWING_DEG = 15.0  # the bar's start swung about the line through the robots
TWIST_DEG = 10.0  # and turned about the vertical
STEP = 0.005  # dualcarry's integration step
SAMPLE = 0.01  # comparison and RotorTM loop period
POSITION_BOUND = 0.02  # m
SWING_BOUND = 1.0  # degrees


def load_rotortm(folder: Path) -> tuple[types.ModuleType, types.ModuleType]:
    """RotorTM's simulation_base and read_params modules, with empty stand-ins for the ROS modules they import."""
    for name, attrs in {
        "rospy": (),
        "visualization_msgs": (),
        "visualization_msgs.msg": ("MarkerArray", "Marker"),
        "nav_msgs": (),
        "nav_msgs.msg": ("Odometry", "Path"),
        "geometry_msgs": (),
        "geometry_msgs.msg": ("PoseStamped", "Wrench", "Point"),
        "sensor_msgs": (),
        "sensor_msgs.msg": ("Imu",),
        "rotor_tm_msgs": (),
        "rotor_tm_msgs.msg": ("RPMCommand", "FMCommand"),
        "quadrotor_msgs": (),
        "quadrotor_msgs.msg": ("ukf_measurement_update",),
    }.items():
        module = types.ModuleType(name)
        for attr in attrs:
            setattr(module, attr, type(attr, (), {}))
        sys.modules.setdefault(name, module)
    for sub in ("rotor_tm_utils/src", "rotor_tm_sim/src"):
        path = folder / sub
        if not path.is_dir():
            raise SystemExit(f"{folder}: not a RotorTM checkout (no {sub})")
        sys.path.insert(0, str(path))
    from rotor_tm_sim import simulation_base  # type: ignore[import-not-found]
    from rotor_tm_utils import read_params  # type: ignore[import-not-found]

    return simulation_base, read_params


def rotortm_params(folder: Path, read_params: types.ModuleType) -> tuple[object, list[object]]:
    import yaml

    config = folder / "rotor_tm_config" / "config"
    mechanism = yaml.safe_load((config / "attach_mechanism/cable/2_robots_long_bar_payload_0-5m.yaml").read_text())
    for rho in mechanism["rho"]:
        rho["z"] = 0.0  # on the bar's axis, as dualcarry's grip points are
    with tempfile.TemporaryDirectory() as tmp:
        mech_file = Path(tmp) / "mechanism.yaml"
        mech_file.write_text(yaml.safe_dump(mechanism))
        pl, quads = read_params.read_params().system_setup(
            str(config / "load_params/long_bar_wood_payload.yaml"),
            str(config / "uav_params") + "/",
            str(mech_file),
            str(config / "control_params/long_bar_payload_cooperative_cable_gains.yaml"),
            str(config / "control_params") + "/",
        )
    return pl, quads


def scenario(pl: object, quads: list[object]) -> dict[str, np.ndarray | float]:
    """Start positions and each robot's constant thrust vector (the hang at rest in equilibrium)."""
    rho = np.asarray(pl.rho_vec_list).T  # type: ignore[attr-defined]  # (2, 3), on the bar in its frame
    length = float(np.linalg.norm(rho[1] - rho[0]))
    cable = float(np.asarray(pl.cable_length)[0])  # type: ignore[attr-defined]
    m_bar = float(pl.mass)  # type: ignore[attr-defined]
    m_uav = float(quads[0].mass)  # type: ignore[attr-defined]
    sin = (DISTANCE - length) / (2 * cable)
    cos = np.sqrt(1 - sin * sin)
    # At rest each cable carries half the bar's weight vertically and leans out by asin(sin): the thrust holds the
    # robot's weight and the cable's pull.
    vertical = 0.5 * m_bar * G
    inward = vertical * sin / cos
    thrust = [np.array([0.0, -inward, m_uav * G + vertical]), np.array([0.0, inward, m_uav * G + vertical])]
    # The robots where the hang at rest puts them (on the y axis, at height 0); the bar turned by TWIST_DEG about
    # the vertical through their midpoint and lowered until both cables are taut, then swung by SWING_DEG about
    # the line through the robots (which keeps every cable's length).
    robots = np.array([[0.0, -0.5 * DISTANCE, 0.0], [0.0, 0.5 * DISTANCE, 0.0]])
    twist, swing = np.radians(TWIST_DEG), np.radians(SWING_DEG)
    turn = np.array([[np.cos(twist), -np.sin(twist), 0.0], [np.sin(twist), np.cos(twist), 0.0], [0.0, 0.0, 1.0]])
    level = rho @ turn.T
    depth = np.sqrt(cable**2 - level[1, 0] ** 2 - (robots[1, 1] - level[1, 1]) ** 2)
    about_y = np.array([[np.cos(swing), 0.0, np.sin(swing)], [0.0, 1.0, 0.0], [-np.sin(swing), 0.0, np.cos(swing)]])
    attach = (level - [0.0, 0.0, depth]) @ about_y.T
    centre = np.array([0.0, 0.0, -depth]) @ about_y.T
    q_turn = np.array([np.cos(twist / 2), 0.0, 0.0, np.sin(twist / 2)])
    q_swing = np.array([np.cos(swing / 2), 0.0, np.sin(swing / 2), 0.0])
    w1, v1 = q_swing[0], q_swing[1:]
    w2, v2 = q_turn[0], q_turn[1:]
    quat = np.concatenate([[w1 * w2 - v1 @ v2], w1 * v2 + w2 * v1 + np.cross(v1, v2)])  # swing ∘ turn
    assert np.allclose(np.linalg.norm(robots - attach, axis=1), cable)
    return {
        "attach": attach,
        "robots": robots,
        "centre": centre,
        "quat": quat,
        "thrust": np.array(thrust),
        "length": length,
        "cable": cable,
        "m_bar": m_bar,
        "m_uav": m_uav,
        "inertia": float(np.asarray(pl.I)[0, 0]),  # type: ignore[attr-defined]
    }


def fly_dualcarry(s: dict, seconds: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    obj = {
        "mass": s["m_bar"],
        "length": s["length"],
        "inertia": s["inertia"],
        "string_length": s["cable"],
        "gripper_mass": 0.0,
    }
    formation = (DISTANCE, s["length"], DISTANCE + 0.3)  # only checks the strings reach: the lengths are given
    positions = np.vstack([s["robots"], s["attach"]])
    rig = _core.ObjectRig(obj, formation, (s["m_uav"], s["m_uav"]), positions)
    per_sample = int(round(SAMPLE / STEP))
    steps = int(round(seconds / SAMPLE))
    robots, centres = [], []
    for _ in range(steps):
        for _ in range(per_sample):
            rig.step(s["thrust"], STEP)
        p = rig.positions()
        robots.append(p[:2].copy())
        centres.append(0.5 * (p[2] + p[3]))
        assert all(rig.taut()), "a string went slack: the scenario is meant taut"
    return (np.arange(1, steps + 1) * SAMPLE, np.array(robots), np.array(centres))


def rotortm_model(simulation_base: types.ModuleType, pl: object, quads: list[object], s: dict) -> object:
    """RotorTM's simulator object without its ROS loop, set up for its cooperative cable EOM."""
    cls = simulation_base.simulation_base
    sim = cls.__new__(cls)
    sim.pl_params = pl
    sim.uav_params = quads
    sim.nquad = 2
    sim.pl_dim_num = 13
    sim.uav_dim_num = 13
    sim.sim_start = False
    sim.ext_force = np.zeros(3)
    sim.ext_torque = np.zeros(3)
    sim.wrench_value = types.SimpleNamespace(force=types.SimpleNamespace(), torque=types.SimpleNamespace())
    sim.rho_vec_list = pl.rho_vec_list  # type: ignore[attr-defined]
    sim.cable_len_list = np.array(pl.cable_length, dtype=float)  # type: ignore[attr-defined]
    sim.cable_is_slack = np.zeros(2)
    thrust = s["thrust"]
    sim.uav_F = np.linalg.norm(thrust, axis=1)  # along each robot's body z
    sim.uav_M = np.zeros((3, 2))
    return sim


def rotortm_state(s: dict) -> np.ndarray:
    x = np.zeros(13 + 13 * 2)
    x[0:3] = s["centre"]
    x[6:10] = s["quat"]
    for i in range(2):
        base = 13 * (i + 1)
        x[base : base + 3] = s["robots"][i]
        # Each robot's attitude: its body z along its thrust (a roll about x), never turning (no moment).
        z = s["thrust"][i] / np.linalg.norm(s["thrust"][i])
        roll = np.arctan2(-z[1], z[2])
        x[base + 6 : base + 10] = [np.cos(roll / 2), np.sin(roll / 2), 0.0, 0.0]
    return x


def fly_rotortm(sim: object, x0: np.ndarray, seconds: float, faithful_loop: bool) -> tuple[np.ndarray, np.ndarray]:
    """RotorTM's EOM from x0; returns (robots (N, 2, 3), payload centre (N, 3)) every SAMPLE s."""
    from scipy.integrate import solve_ivp

    eom = sim.hybrid_cooperative_rigidbody_pl_transportationEOM  # type: ignore[attr-defined]
    steps = int(round(seconds / SAMPLE))
    times = np.arange(1, steps + 1) * SAMPLE
    if not faithful_loop:
        # The EOM keeps the payload's acceleration of its previous call for the cables' tensions (only the robots'
        # equations use it); called twice, the second call uses the one of this state: the same equations,
        # smooth, which an adaptive integrator needs (with the stale value it takes a hundred times more steps).
        def consistent(t: float, x: np.ndarray) -> np.ndarray:
            eom(t, x)
            return np.asarray(eom(t, x))

        sol = solve_ivp(consistent, (0.0, seconds), x0, method="DOP853", rtol=1e-9, atol=1e-11, t_eval=times)
        y = sol.y.T
    else:
        # As its simulation loop runs: RK23 over each 10 ms with SciPy's default tolerance, then every robot put
        # back on its cable's sphere where it drifted beyond it.
        from rotor_tm_utils import utilslib

        rows, x = [], x0.copy()
        rho = np.asarray(sim.rho_vec_list)  # type: ignore[attr-defined]
        cable = sim.cable_len_list  # type: ignore[attr-defined]
        for _ in range(steps):
            x = solve_ivp(eom, (0.0, SAMPLE), x, method="RK23", t_eval=(0.0, SAMPLE)).y[:, -1]
            attach = x[0:3, None] + utilslib.QuatToRot(x[6:10]) @ rho
            for i in range(2):
                base = 13 * (i + 1)
                v = x[base : base + 3] - attach[:, i]
                if np.linalg.norm(v) > cable[i]:
                    x[base : base + 3] = attach[:, i] + cable[i] * v / np.linalg.norm(v)
            rows.append(x.copy())
        y = np.array(rows)
    robots = np.stack([y[:, 13:16], y[:, 26:29]], axis=1)
    return robots, y[:, 0:3]


def compare(ours: tuple, theirs: tuple) -> dict[str, float]:
    _, robots, centres = ours
    their_robots, their_centres = theirs
    swing = _core.swing_angles(
        np.ascontiguousarray(robots[:, 0]), np.ascontiguousarray(robots[:, 1]), np.ascontiguousarray(centres)
    )
    their_swing = _core.swing_angles(
        np.ascontiguousarray(their_robots[:, 0]),
        np.ascontiguousarray(their_robots[:, 1]),
        np.ascontiguousarray(their_centres),
    )
    return {
        "position_max_m": float(np.linalg.norm(centres - their_centres, axis=1).max()),
        "swing_max_deg": float(np.abs(swing - their_swing).max()),
        "swing_range_deg": float(swing.max()),
        "object_travel_m": float(np.linalg.norm(centres - centres[0], axis=1).max()),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rotortm", type=Path, default=os.environ.get("ROTORTM"), help="a RotorTM checkout (or $ROTORTM)")
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    if args.rotortm is None:
        raise SystemExit("give the RotorTM checkout: --rotortm PATH or ROTORTM=PATH")
    simulation_base, read_params = load_rotortm(Path(args.rotortm))
    pl, quads = rotortm_params(Path(args.rotortm), read_params)
    s = scenario(pl, quads)
    wall = time.perf_counter()
    ours = fly_dualcarry(s, args.seconds)
    ours_wall = time.perf_counter() - wall
    report: dict[str, object] = {"load_average": os.getloadavg(), "seconds": args.seconds}
    for name, faithful in (("reference", False), ("rotortm_loop", True)):
        sim = rotortm_model(simulation_base, pl, quads, s)
        wall = time.perf_counter()
        theirs = fly_rotortm(sim, rotortm_state(s), args.seconds, faithful)
        report[name] = {**compare(ours, theirs), "rotortm_wall_s": time.perf_counter() - wall}
    report["dualcarry_wall_s"] = ours_wall
    ref = report["reference"]
    assert isinstance(ref, dict)
    ok = ref["position_max_m"] <= POSITION_BOUND and ref["swing_max_deg"] <= SWING_BOUND
    report["within_bounds"] = ok
    if args.json:
        print(json.dumps(report, indent=1))
    else:
        print(
            f"shared scenario: bar {s['m_bar']:g} kg, {s['length']:.2f} m between its cables of {s['cable']:g} m, "
            f"robots {s['m_uav']:g} kg {DISTANCE:g} m apart; {args.seconds:g} s of free motion"
        )
        for name in ("reference", "rotortm_loop"):
            r = report[name]
            assert isinstance(r, dict)
            print(
                f"against RotorTM's EOM ({name}): object position within {100 * r['position_max_m']:.2f} cm, "
                f"swing within {r['swing_max_deg']:.3f} deg (swing up to {r['swing_range_deg']:.1f} deg, the object "
                f"travels up to {100 * r['object_travel_m']:.1f} cm); RotorTM {r['rotortm_wall_s']:.1f} s wall"
            )
        print(f"dualcarry {ours_wall:.2f} s wall; bounds {100 * POSITION_BOUND:g} cm, {SWING_BOUND:g} deg: "
              f"{'met' if ok else 'NOT met'}")  # fmt: skip
    if not ok:
        sys.exit(1)


if __name__ == "__main__":
    main()
