"""Sweeps: study parsing, design sampling, agreement of the evaluation routes, Parquet
output, resume after a killed run (no row lost, none twice) and the Dask cluster path."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pyarrow.parquet as pq
import pytest

from hymac.errors import InputError
from hymac.studies.evaluate import evaluate_designs, figure_names, route
from hymac.studies.study import design_matrix, load_study, parse_study
from hymac.studies.sweep import read_results, run_sweep


def _study(params, ties=(), **st):
    data = {"study": {"name": "t", "motion": "rr", "chunk_size": 4, **st},
            "sampling": {"method": "grid"}, "parameter": list(params), "tie": list(ties)}
    return parse_study(data)


def test_routes():
    drive = _study([{"field": "differential.basic_ratio", "low": 0.6, "high": 0.8, "num": 2}])
    knots = _study([{"field": "motions.rr.knots[1][3]", "low": -40, "high": -30, "num": 2}])
    cycle = _study([{"field": "motions.rr.knots[4][0]", "low": 0.29, "high": 0.31, "num": 2}])
    link = _study([{"field": "slider_crank.rod_length", "low": 0.2, "high": 0.3, "num": 2}])
    assert [route(s) for s in (drive, knots, cycle, link)] == ["drive", "motion", "scalar", "scalar"]


@pytest.mark.parametrize("arrangement", ["hybrid", "programmable", "reversed"])
def test_drive_route_equals_the_scalar_analysis(arrangement):
    params = [{"field": "differential.basic_ratio", "values": [0.65, 0.74, 0.82]},
              {"field": "differential.belt_ratio", "values": [0.45, 0.6]},
              {"field": "differential.annulus_inertia", "values": [0.029, 0.087]}]
    fast = _study(params, arrangement=arrangement, points=180)
    # a no-op parameter the batch routes cannot take forces the scalar route
    slow = _study(params + [{"field": "slider_crank.rod_length", "values": [0.20]}],
                  arrangement=arrangement, points=180)
    X = design_matrix(fast)
    a = evaluate_designs(fast, np.arange(len(X)), X)
    b = evaluate_designs(slow, np.arange(len(X)), np.column_stack([X, np.full(len(X), 0.2)]))
    assert set(a["route"]) == {"drive"} and set(b["route"]) == {"scalar"}
    for k in figure_names(fast):
        assert np.allclose(a[k], b[k], rtol=1e-9, atol=1e-9), k


@pytest.mark.parametrize("arrangement", ["hybrid", "programmable", "reversed"])
def test_motion_route_equals_the_scalar_analysis(arrangement):
    params = [{"field": "motions.rr.knots[1][3]", "values": [-45.0, -25.0]},
              {"field": "motions.rr.knots[2][0]", "values": [0.17, 0.19]},
              {"field": "servo_motor.inertia", "values": [0.0008, 0.002]}]
    ties = [{"field": "motions.rr.knots[3][0]", "follows": "motions.rr.knots[2][0]", "offset": 0.05}]
    fast = _study(params, ties, points=180, arrangement=arrangement)
    slow = _study(params + [{"field": "slider_crank.rod_length", "values": [0.20]}], ties,
                  points=180, arrangement=arrangement)
    X = design_matrix(fast)
    a = evaluate_designs(fast, np.arange(len(X)), X)
    b = evaluate_designs(slow, np.arange(len(X)), np.column_stack([X, np.full(len(X), 0.2)]))
    assert set(a["route"]) == {"motion"}
    for k in figure_names(fast):
        assert np.allclose(a[k], b[k], rtol=1e-7, atol=1e-9), k


def test_refused_designs_carry_the_config_message():
    s = _study([{"field": "slider_crank.rod_length", "values": [0.03, 0.2]}])
    out = evaluate_designs(s, [0, 1], design_matrix(s))
    assert list(out["feasible"]) == [False, True]
    assert "slider_crank.rod_length" in out["error"][0] and out["error"][1] == ""
    assert np.isnan(out["servo_peak_power_W"][0]) and np.isfinite(out["servo_peak_power_W"][1])


def test_design_matrix_grid_order_and_latin_hypercube():
    s = _study([{"field": "differential.basic_ratio", "values": [0.6, 0.7]},
                {"field": "differential.belt_ratio", "low": 0.4, "high": 0.6, "num": 3}])
    X = design_matrix(s)
    assert X.shape == (6, 2) and list(X[:3, 0]) == [0.6] * 3 and np.allclose(X[:3, 1], [0.4, 0.5, 0.6])
    lhs = parse_study({"study": {"motion": "rr"}, "sampling": {"method": "lhs", "samples": 50, "seed": 3},
                       "parameter": [{"field": "differential.basic_ratio", "low": 0.6, "high": 0.8},
                                     {"field": "servo_motor.inertia", "low": 1e-4, "high": 1e-2,
                                      "scale": "log"}]})
    L = design_matrix(lhs)
    bins = np.floor((L[:, 0] - 0.6) / 0.2 * 50).astype(int)
    assert sorted(bins) == list(range(50))                   # one sample per stratum
    logbins = np.floor(np.log(L[:, 1] / 1e-4) / np.log(100) * 50).astype(int)
    assert sorted(logbins) == list(range(50))
    assert np.array_equal(L, design_matrix(lhs))             # seeded: the same designs again


@pytest.mark.parametrize("data, field", [
    ({"parameter": [{"field": "differential.nope", "low": 0, "high": 1, "num": 2}]}, "parameter[0].field"),
    ({"parameter": [{"field": "differential.basic_ratio", "low": 1, "high": 0.5, "num": 2}]}, "parameter[0].high"),
    ({"parameter": [{"field": "differential.basic_ratio", "low": 0.5, "high": 0.7}]}, "parameter[0].num"),
    ({"parameter": [{"field": "differential.basic_ratio", "low": 0.5, "high": 0.7, "num": 2}],
      "sampling": {"method": "sobol"}}, "sampling.method"),
    ({"parameter": [{"field": "differential.basic_ratio", "low": 0.5, "high": 0.7, "num": 2}],
      "study": {"motion": "zz"}}, "study.motion"),
    ({"parameter": []}, "parameter"),
    # study-wide counts are refused at once, not by every design failing one by one
    ({"parameter": [{"field": "differential.basic_ratio", "low": 0.5, "high": 0.7, "num": 2}],
      "study": {"motion": "rr", "points": 10**8}}, "study.points"),
    ({"parameter": [{"field": "differential.basic_ratio", "low": 0.5, "high": 0.7, "num": 2}],
      "study": {"motion": "rr", "cycles": 10**6}}, "study.cycles"),
])
def test_study_errors_name_the_field(data, field):
    with pytest.raises(InputError) as exc:
        parse_study(data)
    assert exc.value.field == field


def test_a_study_run_with_the_wrong_command_says_which_to_use():
    bounds = [{"field": "differential.basic_ratio", "low": 0.5, "high": 0.7}]
    with pytest.raises(InputError, match="hymac optimise") as exc:
        parse_study({"parameter": bounds, "optimise": {"objective": "servo_peak_power_W"}})
    assert exc.value.field == "optimise"
    with pytest.raises(InputError, match="hymac sweep") as exc:
        parse_study({"parameter": [dict(bounds[0], num=2)], "sampling": {"method": "grid"}},
                    optimiser=True)
    assert exc.value.field == "sampling"


def _write_slow_study(path, n=60, chunk=2):
    values = ", ".join(f"{v:.6f}" for v in np.linspace(0.18, 0.26, n))
    path.write_text(textwrap.dedent(f"""
        [study]
        name = "resume"
        motion = "rr"
        points = 120
        chunk_size = {chunk}
        [sampling]
        method = "grid"
        [[parameter]]
        field = "slider_crank.rod_length"
        values = [{values}]
        """))
    return path


def _kill_sweep_after(study_file, out, scheduler, chunks, seconds):
    """Run the sweep in a child process (its own session: client, scheduler and workers)
    and SIGKILL it once ``chunks`` chunk files exist; returns the finished chunk files."""
    script = ("import sys\nfrom hymac.studies.study import load_study\n"
              "from hymac.studies.sweep import run_sweep\n"
              f"run_sweep(load_study(sys.argv[1]), sys.argv[2], {scheduler}, "
              "progress=False, figures=False)\n")
    proc = subprocess.Popen([sys.executable, "-c", script, str(study_file), str(out)],
                            start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    folder = out / "chunks"
    deadline = time.monotonic() + seconds
    try:
        while len(list(folder.glob("chunk-*.parquet"))) < chunks:
            assert proc.poll() is None, "the sweep ended before it could be killed"
            assert time.monotonic() < deadline
            time.sleep(0.005)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    return sorted(folder.glob("chunk-*.parquet"))


def test_resume_after_a_killed_sweep_loses_and_repeats_no_row(tmp_path):
    study_file = _write_slow_study(tmp_path / "study.toml")
    out = tmp_path / "out"
    done = _kill_sweep_after(study_file, out, "scheduler='synchronous'", chunks=3, seconds=60)
    assert 3 <= len(done) < 30, "the kill must land mid-run"
    assert not (out / "results.parquet").exists()
    before = {p.name: p.stat().st_mtime_ns for p in done}
    r = run_sweep(load_study(study_file), out, scheduler="synchronous", progress=False,
                  figures=False)
    assert r.skipped == len(done) and r.computed == 30 - len(done)
    assert {p.name: p.stat().st_mtime_ns for p in done} == before   # finished chunks kept
    table = pq.read_table(out / "results.parquet")
    ids = table.column("design").to_numpy()
    assert table.num_rows == 60 and np.array_equal(np.sort(ids), np.arange(60))
    assert np.allclose(table.column("slider_crank.rod_length").to_numpy(), np.linspace(0.18, 0.26, 60))
    again = run_sweep(load_study(study_file), out, scheduler="synchronous", progress=False,
                      figures=False)
    assert again.computed == 0 and read_results(out, 60).num_rows == 60


def test_another_study_in_the_directory_is_refused(tmp_path):
    a = _write_slow_study(tmp_path / "a.toml", n=4, chunk=4)
    b = _write_slow_study(tmp_path / "b.toml", n=5, chunk=4)
    run_sweep(load_study(a), tmp_path / "out", scheduler="synchronous", progress=False, figures=False)
    with pytest.raises(InputError, match="another study"):
        run_sweep(load_study(b), tmp_path / "out", scheduler="synchronous", progress=False)
    r = run_sweep(load_study(b), tmp_path / "out", scheduler="synchronous", progress=False,
                  figures=False, fresh=True)
    assert r.computed == 2 and r.summary["designs"] == 5


def test_local_dask_cluster_writes_figures_and_summary(tmp_path):
    s = _study([{"field": "differential.basic_ratio", "low": 0.6, "high": 0.85, "num": 6},
                {"field": "differential.belt_ratio", "low": 0.4, "high": 0.7, "num": 4}],
               points=120)
    r = run_sweep(s, tmp_path, scheduler="local", workers=1, progress=False)
    assert r.computed == 6 and r.summary["feasible"] == 24
    assert (tmp_path / "report.html").is_file() and len(r.files["figures"]) >= 3
    best = r.summary["best"]["servo_peak_power_W"]
    table = pq.read_table(tmp_path / "results.parquet")
    assert best["value"] == pytest.approx(np.min(table.column("servo_peak_power_W").to_numpy()))


def test_closed_loop_setups_reuse_the_analysis_exactly():
    # plant-only fields reuse one inverse analysis; a no-op geometric parameter forces the
    # full route (re-parse + motion_setup per design): the plants and commands must agree
    from hymac.studies.closed_loop import setups
    params = [{"field": "differential.annulus_inertia", "values": [0.029, 0.087]},
              {"field": "constant_speed_motor.inertia", "values": [0.0062, 0.03]},
              {"field": "gains.rr.Kg1", "values": [160.0, 171.0]},
              {"field": "gains.rr.Kv2", "values": [2.0, 3.0]}]
    for arrangement in ("hybrid", "reversed", "programmable"):
        fast = _study(params, kind="simulation", arrangement=arrangement)
        slow = _study(params + [{"field": "slider_crank.rod_length", "values": [0.20]}],
                      kind="simulation", arrangement=arrangement)
        X = design_matrix(fast)
        out_f, out_s = (evaluate_designs.__globals__["_empty"](s, len(X)) for s in (fast, slow))
        a = setups(fast, X, out_f)
        b = setups(slow, np.column_stack([X, np.full(len(X), 0.2)]), out_s)
        assert len(a) == len(b) == len(X)
        for (_, sa), (_, sb) in zip(a, b):
            assert np.allclose(sa.plant.to_vector(), sb.plant.to_vector(), rtol=1e-12, atol=0)
            assert np.array_equal(sa.command.angle, sb.command.angle)
            assert sa.design_constant_speed == sb.design_constant_speed


def test_closed_loop_sweep_figures():
    s = _study([{"field": "gains.rr.Kg2", "values": [40.0, 160.0]}], kind="simulation", cycles=3)
    out = evaluate_designs(s, [0, 1], design_matrix(s))
    assert list(out["feasible"]) == [True, True] and set(out["route"]) == {"simulation"}
    # a stiffer servo loop follows the cam more closely
    assert out["slider_error_max_m"][1] < out["slider_error_max_m"][0] < 0.01
    assert np.all(out["constant_speed_fluctuation"] > 0)


def test_a_design_whose_constant_speed_motor_cannot_keep_up_is_infeasible():
    s = _study([{"field": "gains.rr.Kg1", "values": [171.0, 10.0]}], kind="simulation", cycles=2)
    out = evaluate_designs(s, [0, 1], design_matrix(s))
    assert list(out["feasible"]) == [True, False]
    assert "constant-speed motor ran at" in out["error"][1] and out["error"][0] == ""
    assert np.isnan(out["slider_error_max_m"][1]) and np.isfinite(out["slider_error_max_m"][0])


def test_closed_loop_sweep_applies_the_process_load(tmp_path):
    params = [{"field": "gains.rr.Kg2", "values": [80.0, 120.0]}]
    loaded = _study(params, kind="simulation", cycles=2, config=_lossy_loaded_config(tmp_path))
    free = _study(params, kind="simulation", cycles=2)
    a = evaluate_designs(loaded, [0, 1], design_matrix(loaded))
    b = evaluate_designs(free, [0, 1], design_matrix(free))
    assert a["feasible"].all() and b["feasible"].all()
    assert np.all(a["servo_torque_rms_Nm"] > 1.5 * b["servo_torque_rms_Nm"])


def test_existing_cluster_by_address(tmp_path):
    from distributed import LocalCluster
    s = _study([{"field": "differential.basic_ratio", "values": [0.6, 0.7, 0.8]},
                {"field": "servo_motor.inertia", "values": [0.001, 0.002]}], points=90)
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                      dashboard_address=None) as cluster:
        r = run_sweep(s, tmp_path, scheduler=cluster.scheduler_address, progress=False,
                      figures=False)
    assert r.computed == 2 and read_results(tmp_path, 6).num_rows == 6


def test_random_sampling_is_seeded_and_inside_the_bounds():
    data = {"study": {"motion": "rr"}, "sampling": {"method": "random", "samples": 40, "seed": 9},
            "parameter": [{"field": "differential.basic_ratio", "low": 0.6, "high": 0.8}]}
    X = design_matrix(parse_study(data))
    assert X.shape == (40, 1) and X.min() >= 0.6 and X.max() <= 0.8
    assert np.array_equal(X, design_matrix(parse_study(data)))
    data["sampling"]["seed"] = 10
    assert not np.array_equal(X, design_matrix(parse_study(data)))


def test_gains_need_the_closed_loop():
    with pytest.raises(InputError) as exc:
        _study([{"field": "gains.rr.Kg2", "values": [40.0, 80.0]}])
    assert exc.value.field == "parameter[0].field" and "closed loop" in str(exc.value)


def _lossy_loaded_config(tmp_path):
    from importlib import resources
    text = resources.files("hymac.data").joinpath("thesis-rig.toml").read_text()
    text = text.replace("annulus_inertia = 0.029", "annulus_inertia = 0.029\nefficiency = 0.9")
    text = text.replace("[motions.rr]", "[motions.rr]\nload = {position = [0.06, 0.09, 0.118], "
                        "force = [0.0, 400.0, 150.0], stroke = \"rise\"}")
    cfg = tmp_path / "lossy.toml"
    cfg.write_text(text)
    return str(cfg)


@pytest.mark.parametrize("arrangement", ["hybrid", "programmable", "reversed"])
@pytest.mark.parametrize("kind", ["drive", "motion"])
def test_losses_and_process_loads_on_the_batch_routes(tmp_path, arrangement, kind):
    """A differential with losses (swept too) and a press load on the slider: the batch
    routes give the scalar analysis' figures, in every arrangement."""
    cfg = _lossy_loaded_config(tmp_path)
    params = [{"field": "differential.basic_ratio", "values": [0.7, 0.8]},
              {"field": "differential.efficiency", "values": [0.85, 0.95]}]
    if kind == "motion":
        params.append({"field": "motions.rr.knots[1][3]", "values": [-40.0, -30.0]})
    fast = _study(params, config=cfg, points=120, arrangement=arrangement)
    slow = _study(params + [{"field": "slider_crank.rod_length", "values": [0.20]}],
                  config=cfg, points=120, arrangement=arrangement)
    assert route(fast) == kind
    X = design_matrix(fast)
    a = evaluate_designs(fast, np.arange(len(X)), X)
    b = evaluate_designs(slow, np.arange(len(X)), np.column_stack([X, np.full(len(X), 0.2)]))
    assert set(b["route"]) == {"scalar"} and a["feasible"].all()
    for k in figure_names(fast):
        assert np.allclose(a[k], b[k], rtol=1e-6, atol=1e-9), k
    eta = X[:, 1]
    assert len(set(np.round(a["servo_torque_rms_Nm"][eta == 0.85], 12)) &
               set(np.round(a["servo_torque_rms_Nm"][eta == 0.95], 12))) == 0   # eta matters


def test_resume_after_killing_a_dask_run(tmp_path):
    # the same guarantee on the Dask path: the client (and its local cluster) killed after
    # its first chunks; the rerun keeps those and computes only the rest
    study_file = _write_slow_study(tmp_path / "study.toml", n=40, chunk=2)
    out = tmp_path / "out"
    done = len(_kill_sweep_after(study_file, out, "scheduler='local', workers=1", chunks=2,
                                 seconds=90))
    assert 2 <= done < 20
    r = run_sweep(load_study(study_file), out, scheduler="synchronous", progress=False,
                  figures=False)
    assert r.skipped == done and r.computed == 20 - done
    ids = pq.read_table(out / "results.parquet").column("design").to_numpy()
    assert ids.size == 40 and np.array_equal(np.sort(ids), np.arange(40))


@pytest.mark.parametrize("motion", ["rr", "rdr", "rrd"])
def test_vectorised_position_range_is_exact(motion):
    from hymac.motion import MotionProfile
    from hymac.motion.presets import thesis_knots
    from hymac.studies.evaluate import knot_position_range
    rng = np.random.default_rng(4)
    k0 = np.asarray(thesis_knots(motion), float)
    K = np.repeat(k0[None], 120, axis=0)
    K[:, :, 3] += rng.uniform(-30, 30, K.shape[:2])
    K[:, -1, 3] = K[:, 0, 3]
    K[:, 1:-1, 0] += rng.uniform(-0.01, 0.01, (120, k0.shape[0] - 2))
    lo, hi = knot_position_range(K)
    ref = np.array([MotionProfile.from_knots(k).position_range() for k in K])
    assert np.allclose(lo, ref[:, 0], rtol=0, atol=1e-14)
    assert np.allclose(hi, ref[:, 1], rtol=0, atol=1e-14)


def test_motion_route_refuses_what_the_config_refuses():
    # R-D-R with a0 = 32.5 overshoots the top dead centre by 0.28 um between samples
    params = [{"field": "motions.rdr.knots[0][3]", "values": [31.0, 32.5, 40.0]}]
    ties = [{"field": "motions.rdr.knots[3][3]", "follows": "motions.rdr.knots[0][3]"}]
    fast = _study(params, ties, motion="rdr", points=120)
    slow = _study(params + [{"field": "slider_crank.rod_length", "values": [0.20]}], ties,
                  motion="rdr", points=120)
    X = design_matrix(fast)
    a = evaluate_designs(fast, [0, 1, 2], X)
    b = evaluate_designs(slow, [0, 1, 2], np.column_stack([X, np.full(3, 0.2)]))
    assert list(a["feasible"]) == list(b["feasible"]) == [True, False, False]
    assert all(e.startswith("motions.rdr.knots = ") for e in a["error"][1:] + b["error"][1:])


def test_speed_steps_and_jumps_are_flagged_alike_by_every_route():
    # R-D-R with a0 changed at knot 0 only: at the wrap the slider rests at x = 0 while its
    # acceleration steps (8.56 -> a0): a crank speed step; moving x at the wrap: a jump
    for field, values, flag in (("motions.rdr.knots[0][3]", [4.0, 12.0], "speed_step"),
                                ("motions.rdr.knots[3][1]", [0.001, 0.002], "discontinuous")):
        fast = _study([{"field": field, "values": values}], motion="rdr", points=120)
        slow = _study([{"field": field, "values": values},
                       {"field": "slider_crank.rod_length", "values": [0.20]}], motion="rdr", points=120)
        X = design_matrix(fast)
        a = evaluate_designs(fast, [0, 1], X)
        b = evaluate_designs(slow, [0, 1], np.column_stack([X, np.full(2, 0.2)]))
        assert list(a[flag]) == list(b[flag]) == [True, True], flag
    ok = _study([{"field": "motions.rr.knots[1][3]", "values": [-30.0]}], points=120)
    r = evaluate_designs(ok, [0], design_matrix(ok))
    assert not r["speed_step"][0] and not r["discontinuous"][0]


def test_four_bar_study_routes_agree():
    from pathlib import Path
    from hymac.studies.study import load_study
    s = load_study(Path(__file__).parents[2] / "examples" / "studies" / "four-bar-swing-lhs.toml")
    X = design_matrix(s)[:6]
    a = evaluate_designs(s, np.arange(6), X)
    from dataclasses import replace
    from hymac.studies.study import Parameter
    slow = replace(s, parameters=s.parameters + (Parameter("four_bar.coupler", values=(0.12,)),))
    b = evaluate_designs(slow, np.arange(6), np.column_stack([X, np.full(6, 0.12)]))
    assert set(a["route"]) == {"motion"} and set(b["route"]) == {"scalar"}
    for k in figure_names(s):
        assert np.allclose(a[k], b[k], rtol=1e-7, atol=1e-9), k


def test_the_scalar_route_says_its_extremes_are_the_samples():
    """The scalar route's ``obtained`` text names what its rows hold: the extremes of the
    study's samples (as the batch routes', so that every row of a study means the same),
    not the exact extremes ``hymac analyse`` prints, which lie beyond the samples'."""
    import pyarrow as pa

    from hymac.analysis.analyse import analyse_motion
    from hymac.config import parse_rig
    from hymac.studies.study import apply_design
    from hymac.studies.sweep import summarise

    s = _study([{"field": "slider_crank.rod_length", "values": [0.22]}], points=36)
    X = design_matrix(s)
    row = evaluate_designs(s, np.arange(len(X)), X)
    assert list(row["route"]) == ["scalar"]
    rig = parse_rig(apply_design(s, X[0]), source=s.config_source)
    sv = analyse_motion(rig, rig.motions["rr"], ["hybrid"], points=36,
                        step_study=False).arrangements["hybrid"].servo
    exact = sv.figures().torque.max
    assert exact.obtained == "exact"
    assert row["servo_torque_max_Nm"][0] == float(np.max(sv.torque))       # the samples'
    assert exact.value > row["servo_torque_max_Nm"][0] * (1 + 1e-6)     # not the exact one
    text = summarise(s, pa.table(row), 0.0, 1, 0)["obtained"]["scalar"]
    assert "extremes sampled at 36 points a cycle" in text and "exact" not in text
