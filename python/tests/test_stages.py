"""The stages one by one: exact where numpy can say what they must give, and chained by hand
into an altitude near the truth."""
import numpy as np
import pytest

import evalt


@pytest.fixture(scope="module")
def flight(tiny):
    return evalt.read_flight(tiny)


def test_slicer_windows_cover_the_events_exactly(flight):
    slicer = evalt.Slicer(window_us=20_000)
    slices = []
    for batch in np.array_split(flight.events, 13):
        slices += slicer.push(batch)
    slices += slicer.flush()
    assert [s.index for s in slices] == list(range(len(slices)))
    assert all(s.t_end - s.t_begin == 20_000 for s in slices)
    assert np.array_equal(np.concatenate([s.events for s in slices]), flight.events)
    for s in slices:
        assert s.events.size == 0 or (s.events["t"].min() >= s.t_begin and s.events["t"].max() < s.t_end)
    with pytest.raises(ValueError, match="window"):
        evalt.Slicer(window_us=0)
    with pytest.raises(ValueError, match="mode"):
        evalt.Slicer(mode="by_magic")


def test_edge_image_is_the_clipped_count(flight):
    events = flight.events[:5000]
    image = evalt.EdgeAccumulator((160, 120), contribution=70).accumulate(events)
    counts = np.zeros((120, 160), np.int64)
    np.add.at(counts, (events["y"], events["x"]), 1)
    assert image.dtype == np.uint8 and image.shape == (120, 160)
    assert np.array_equal(image, np.minimum(255, 70 * counts))
    with pytest.raises(ValueError, match="outside the 100x100"):
        evalt.EdgeAccumulator((100, 100)).accumulate(events)


def test_corners_are_on_edges_best_first(flight):
    image = evalt.EdgeAccumulator((160, 120)).accumulate(flight.events[:5000])
    corners, scores = evalt.GradientScoredFast(max_corners=40).detect(image)
    assert 0 < len(corners) <= 40 and corners.shape == (len(scores), 2)
    assert np.all(np.diff(scores) <= 0)
    x, y = corners[:, 0].astype(int), corners[:, 1].astype(int)
    assert np.all(image[y, x] > 0) and x.min() >= 3 and y.min() >= 3 and x.max() < 157 and y.max() < 117
    with pytest.raises(ValueError, match="uint8"):
        evalt.GradientScoredFast().detect(image.astype(np.float32))


def test_the_stages_by_hand_give_an_altitude_near_the_truth(flight):
    camera = flight.camera
    slicer = evalt.Slicer(window_us=20_000)
    accumulator = evalt.EdgeAccumulator(camera.resolution)
    fast, lk = evalt.GradientScoredFast(), evalt.PyrLK(window=(21, 21), levels=4)
    derotator = evalt.Derotator("spherical", camera)
    estimator = evalt.AltitudeEstimator(tilt_deg=camera.tilt_deg)
    tel, truth = flight.telemetry, flight.truth
    corners, errors = np.zeros((0, 2), np.float32), []
    for s in slicer.push(flight.events) + slicer.flush():
        image = accumulator.accumulate(s.events) if s.events.size else np.zeros((120, 160), np.uint8)
        flow = lk.process(image, s.mid_time, corners)
        corners, _ = fast.detect(image)
        if flow is None or len(flow) == 0:
            continue
        assert flow.t_to == s.mid_time and flow.vectors["start"].shape == (len(flow), 2)
        derotated = derotator.derotate(flow, flight.imu)
        if derotated is None:
            continue
        k = np.searchsorted(tel["t"], s.mid_time)
        a = estimator.estimate(derotated, tel["airspeed"][k], tel["roll"][k], tel["pitch"][k])
        if a["altitude_m"] is not None:
            errors.append(abs(a["altitude_m"] / np.interp(s.mid_time, truth["t"], truth["altitude"]) - 1))
            assert set(a["model_error"]) == {"velocity", "flow_scale", "camera", "attitude", "rotation"}
            assert a["model_error"]["rotation"] > 0  # the gyro's bias, 0.1 deg/s by default
    assert len(errors) > 50
    assert np.median(errors) < 0.1


def test_with_a_known_direction_tracks_turned_from_its_flow_are_dropped(flight):
    camera = flight.camera
    accumulator, fast, lk = evalt.EdgeAccumulator(camera.resolution), evalt.GradientScoredFast(), evalt.PyrLK()
    derotator = evalt.Derotator("spherical", camera)
    gated = evalt.AltitudeEstimator(tilt_deg=camera.tilt_deg)
    every_track = evalt.AltitudeEstimator(tilt_deg=camera.tilt_deg, max_flow_angle_deg=0)
    tel, corners = flight.telemetry, np.zeros((0, 2), np.float32)
    used = {"gated": 0, "every": 0, "gated on the nose": 0, "every on the nose": 0}
    for s in evalt.Slicer(window_us=20_000).push(flight.events):
        image = accumulator.accumulate(s.events)
        flow = lk.process(image, s.mid_time, corners)
        corners, _ = fast.detect(image)
        derotated = derotator.derotate(flow, flight.imu) if flow is not None and len(flow) else None
        if derotated is None:
            continue
        k = np.searchsorted(tel["t"], s.mid_time)
        state = (tel["airspeed"][k], tel["roll"][k], tel["pitch"][k])
        known = (tel["airspeed"][k], 0.0, 0.0)  # told the nose's direction as if known
        used["gated"] += gated.estimate(derotated, *state, velocity_body=known)["features_used"]
        used["every"] += every_track.estimate(derotated, *state, velocity_body=known)["features_used"]
        used["gated on the nose"] += gated.estimate(derotated, *state)["features_used"]
        used["every on the nose"] += every_track.estimate(derotated, *state)["features_used"]
    assert 0 < used["gated"] < used["every"]
    assert used["gated on the nose"] == used["every on the nose"] > 0
    with pytest.raises(evalt.ConfigError):
        evalt.AltitudeEstimator(max_flow_angle_deg=91)


def test_derotation_needs_the_gyro_over_the_interval(flight):
    lk = evalt.PyrLK()
    image = evalt.EdgeAccumulator((160, 120)).accumulate(flight.events[:3000])
    assert lk.process(image, 1_010_000, np.zeros((0, 2), np.float32)) is None
    corners, _ = evalt.GradientScoredFast().detect(image)
    flow = lk.process(image, 1_030_000, corners)
    assert len(flow) == len(corners) and flow.vectors["tracked"].any()
    late = flight.imu[flight.imu["t"] > 1_020_000]
    assert evalt.Derotator("planar", flight.camera).derotate(flow, late) is None
    with pytest.raises(evalt.ConfigError):
        evalt.Derotator("sideways", flight.camera)
