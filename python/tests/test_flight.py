"""Flights: read, simulated and made of arrays; run_flight gives exactly `evalt run`'s trace."""
import csv
import json
import warnings

import numpy as np
import pytest

import evalt

TIMING = {"process_ms", "slack_ms"}


def cli_trace(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def as_written(column, value):
    """A trace value as the trace CSV writes it (evalt/evaluation/trace.cpp)."""
    if isinstance(value, str):
        return value
    if column in ("t_us", "events", "features", "vectors", "events_used"):
        return str(int(value))
    if np.isnan(value):
        return ""
    if column in ("window_ms", "mean_flow_px", "sigma_inflation"):
        return "%.6g" % value
    return ("%.4g" if column.endswith("sigma_m") else "%.9g") % value


def assert_same_as_cli(trace, rows):
    assert len(trace) == len(rows) > 10
    columns = [c for c in rows[0] if c not in TIMING]
    assert set(columns) <= set(trace.dtype.names)
    for i, row in enumerate(rows):
        for c in columns:
            assert as_written(c, trace[c][i]) == row[c], f"slice {i}, column {c}"


def assert_same_trace(a, b):
    """The same records, field by field (NaN equal to NaN), timing aside."""
    assert len(a) == len(b)
    for c in a.dtype.names:
        if c not in TIMING:
            assert np.array_equal(a[c], b[c], equal_nan=a[c].dtype.kind == "f"), c


def without_timing(report):
    return {k: v for k, v in report.items() if k not in ("realtime_fraction", "mean_process_ms", "settings")}


def test_the_bundled_flight_runs_as_the_cli_runs_it(tmp_path, tiny, cli):
    cli("run", "--flight", tiny, "--out", tmp_path / "cli.csv", "--report", tmp_path / "cli.json")
    trace, metrics = evalt.run_flight(evalt.read_flight(tiny), out=tmp_path / "py.csv")
    assert trace.dtype == evalt.TRACE_DTYPE
    assert_same_as_cli(trace, cli_trace(tmp_path / "cli.csv"))
    report = json.loads((tmp_path / "cli.json").read_text())
    assert without_timing(metrics) == without_timing(report)
    assert metrics["settings"] == report["settings"]
    # The CSV it wrote is the CLI's, but for the timing columns.
    strip = lambda rows: [{k: v for k, v in r.items() if k not in TIMING} for r in rows]
    assert strip(cli_trace(tmp_path / "py.csv")) == strip(cli_trace(tmp_path / "cli.csv"))


def test_the_traces_text_fields_hold_the_longest_names():
    # numpy cuts a string at its field's size: every name a trace writes must fit whole.
    longest = {"velocity_source": "calibrated-groundspeed", "skip": "too few events", "state": "fresh"}
    for field, name in longest.items():
        assert evalt.TRACE_DTYPE[field].itemsize // 4 >= len(name), field


@pytest.mark.parametrize("threads", [2, 3])
def test_threads_as_the_cli_takes_them(tmp_path, tiny, cli, threads):
    cli("run", "--flight", tiny, "--threads", threads, "--out", tmp_path / "cli.csv")
    trace, _ = evalt.run_flight(evalt.read_flight(tiny), threads=threads)
    assert_same_as_cli(trace, cli_trace(tmp_path / "cli.csv"))


def test_a_simulated_flight_runs_as_the_cli_runs_it(tmp_path, cli, simulated_args, simulated_dir):
    cli("run", "--flight", simulated_dir, "--out", tmp_path / "cli.csv", "--report", tmp_path / "cli.json")
    flight = evalt.simulate(**simulated_args)
    assert flight.files is None and flight.summary["events"] == len(flight.events)
    trace, metrics = evalt.run_flight(flight)
    assert_same_as_cli(trace, cli_trace(tmp_path / "cli.csv"))
    assert without_timing(metrics) == without_timing(json.loads((tmp_path / "cli.json").read_text()))
    # The same events and logs as the CLI's folder holds.
    recorded = evalt.read_flight(simulated_dir)
    assert np.array_equal(recorded.events, flight.events)
    for log in ("imu", "telemetry", "truth"):
        assert_same_trace(getattr(recorded, log), getattr(flight, log))


def test_simulate_into_a_folder_is_the_cli_s_folder(tmp_path, simulated_args, simulated_dir):
    flight = evalt.simulate(out=tmp_path / "f", **simulated_args)
    assert flight.files["events"].name == "events.aedat4"
    for name in ("imu.csv", "telemetry.csv", "rtk.csv", "camera.yaml"):
        assert (tmp_path / "f" / name).read_bytes() == (simulated_dir / name).read_bytes(), name


def test_a_flight_of_arrays_runs_as_its_files(tiny):
    recorded = evalt.read_flight(tiny)
    copy = evalt.Flight(recorded.camera, recorded.events, recorded.imu, recorded.telemetry, recorded.truth)
    assert_same_trace(evalt.run_flight(copy)[0], evalt.run_flight(recorded)[0])


def test_the_flight_s_contents(tiny):
    f = evalt.read_flight(tiny)
    assert (f.camera.width, f.camera.height) == (160, 120) and f.camera.R_cam_imu.shape == (3, 3)
    # Its camera file does not say how well it is calibrated: a checkerboard's and a measured mount's.
    assert (f.camera.focal_length_sigma, f.camera.tilt_sigma_deg) == (0.005, 0.5)
    exact = evalt.Camera(160, 120, 100, 100, focal_length_sigma=0, tilt_sigma_deg=0)
    assert (exact.focal_length_sigma, exact.tilt_sigma_deg) == (0, 0)
    assert f.imu.dtype == evalt.IMU_DTYPE and f.telemetry.dtype == evalt.TELEMETRY_DTYPE
    first = np.genfromtxt(tiny / "imu.csv", delimiter=",", names=True, max_rows=1)
    assert f.imu["t"][0] == int(first["t"]) and f.imu["gz"][0] == first["gz"]
    assert len(f.truth) > 0 and f.truth["phase"][0] == "landing"
    assert np.isnan(f.telemetry["vn"]).all()  # the log has no ground velocity
    assert sum(len(b) for b in f.open_events(10000)) == len(f.events)


def test_run_flight_configs_and_outputs(tmp_path, tiny):
    f = evalt.read_flight(tiny)
    fixed = {"slicer": {"window_ms": 10}, "adaptive_slicing": {"enabled": False}}
    trace, metrics = evalt.run_flight(f, fixed, report=tmp_path / "r.json", plot=tmp_path / "a.png")
    assert np.all(trace["window_ms"] == 10)
    assert json.loads((tmp_path / "r.json").read_text())["slices"] == metrics["slices"] == len(trace)
    assert (tmp_path / "a.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    (tmp_path / "c.yaml").write_text("slicer:\n  window_ms: 10\nadaptive_slicing:\n  enabled: 0\n")
    assert_same_trace(evalt.run_flight(f, tmp_path / "c.yaml")[0], trace)


def test_bad_configs_and_flights(tmp_path, tiny):
    f = evalt.read_flight(tiny)
    with pytest.raises(ValueError, match="slicerr"):
        evalt.run_flight(f, {"slicerr": {"window_ms": 10}})
    with pytest.raises(ValueError, match="window"):
        evalt.run_flight(f, {"slicer": {"window_ms": -5}, "adaptive_slicing": {"enabled": False}})
    with pytest.raises(ValueError, match="threads"):
        evalt.run_flight(f, threads=-1)
    with pytest.raises(OSError):
        evalt.read_flight(tmp_path)
    with pytest.raises(TypeError, match="unexpected keyword argument 'widht'"):
        evalt.simulate(widht=10)
    with pytest.raises(ValueError, match="width"):
        evalt.simulate(width=0)
    with pytest.raises(ValueError, match="turn_coordination"):
        evalt.simulate(turn_coordination=1.5)
    with pytest.raises(ValueError, match="sideslip_deg"):
        evalt.simulate(sideslip_deg=30)
    cam = f.camera
    with pytest.raises(ValueError, match="outside the 160x120 sensor"):
        bad = f.events[:100].copy()
        bad["x"][3] = 500
        evalt.Flight(cam, bad, f.imu, f.telemetry)


def test_telemetry_cut_short_warns(tmp_path, tiny):
    f = evalt.read_flight(tiny)
    short = evalt.Flight(f.camera, f.events, f.imu, f.telemetry[: len(f.telemetry) // 2])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        evalt.run_flight(short)
    assert any("telemetry ends" in str(w.message) for w in caught)


def test_a_dataset_sequence_runs_as_the_cli_runs_it(tmp_path, cli):
    seq = tmp_path / "quad_davis_with_gt"
    cli("simulate", "--scenario", "quad", "--format", "uzh-fpv", "--out", seq, "--duration", "1", "--start", "8",
        "--width", "96", "--height", "72")
    cli("run", "--dataset", seq, "--out", tmp_path / "cli.csv", "--report", tmp_path / "cli.json")
    flight = evalt.read_dataset(seq)
    first_pose = [line.split() for line in open(seq / "groundtruth.txt") if not line.startswith("#")][0]
    # The camera is the IMU here (no lever arm): its height is the pose's z above z = 0.
    assert flight.truth["altitude"][0] == pytest.approx(float(first_pose[4]), abs=1e-12)
    assert flight.camera.tilt_deg == 0
    assert len(flight.telemetry) == len(flight.truth) > 100
    trace, metrics = evalt.run_flight(flight)
    assert_same_as_cli(trace, cli_trace(tmp_path / "cli.csv"))
    assert metrics["settings"]["velocity"] == "ground-truth poses"
    assert metrics["settings"]["dataset"] == json.load(open(tmp_path / "cli.json"))["settings"]["dataset"]
    with pytest.raises(ValueError):
        evalt.read_dataset(seq, layout="euroc")
    with pytest.raises(OSError):
        evalt.read_dataset(tmp_path / "no such folder")
