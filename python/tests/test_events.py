"""Event files as numpy arrays: read, iterated in batches, written back, and the errors."""
import numpy as np
import pytest

import evalt

PACKED = np.dtype([("t", "<i8"), ("x", "<u2"), ("y", "<u2"), ("p", "u1")])


@pytest.fixture(scope="module")
def events(tiny):
    return evalt.read_events(tiny / "events.aedat4")


def test_read_events_is_the_library_layout(events):
    assert events.dtype == evalt.EVENT_DTYPE
    assert events.dtype.itemsize == 16 and events.dtype.fields["x"][1] == 8
    assert len(events) == 143307
    assert np.all(np.diff(events["t"]) >= 0)
    assert events["x"].max() < 160 and events["y"].max() < 120
    assert set(np.unique(events["p"])) == {0, 1}


def test_batches_are_bounded_views_that_add_up(tiny, events):
    with evalt.open_events(tiny / "events.aedat4", max_events=5000) as f:
        assert f.resolution == (160, 120)
        assert f.format == "aedat4"
        batches = list(f)
    assert max(len(b) for b in batches) <= 5000
    assert not batches[0].flags.writeable
    assert np.array_equal(np.concatenate(batches), events)


def test_a_closed_reader_is_an_error(tiny):
    with evalt.open_events(tiny / "events.aedat4") as f:
        next(iter(f))
    with pytest.raises(ValueError, match="closed"):
        next(f)


@pytest.mark.parametrize("name", ["e.aedat4", "e.csv", "e.txt"])
def test_write_then_read_gives_the_same_events(tmp_path, events, name):
    evalt.write_events(tmp_path / name, events, resolution=(160, 120))
    back = evalt.read_events(tmp_path / name, resolution=(160, 120))
    assert np.array_equal(back, events)


def test_write_takes_batches_and_other_integer_layouts(tmp_path, events):
    packed = np.empty(len(events), PACKED)
    for f in "txyp":
        packed[f] = events[f]
    evalt.write_events(tmp_path / "a.aedat4", packed)  # the size from the events' bounding box
    evalt.write_events(tmp_path / "b.csv", np.array_split(events, 7), resolution=(160, 120))
    assert np.array_equal(evalt.read_events(tmp_path / "a.aedat4"), events)
    assert np.array_equal(evalt.read_events(tmp_path / "b.csv"), events)
    with evalt.open_events(tmp_path / "a.aedat4") as f:
        assert f.resolution == (int(events["x"].max()) + 1, int(events["y"].max()) + 1)


def bad_arrays(events):
    floats = np.zeros(3, [("t", "<f8"), ("x", "<u2"), ("y", "<u2"), ("p", "u1")])
    unsorted = events[:10].copy()
    unsorted["t"][5] = 0
    return {
        "a float time": (floats, "must be an integer"),
        "no structure": (np.zeros(10, np.int64), "structured"),
        "a missing field": (np.zeros(3, [("t", "<i8"), ("x", "<u2"), ("y", "<u2")]), "no field 'p'"),
        "a 2-D array": (np.zeros((2, 2), evalt.EVENT_DTYPE), "1-D"),
        "an empty array": (events[:0], "empty"),
        "unsorted times": (unsorted, "must not decrease"),
        "a strided view": (events[::2], "C-contiguous"),
        "a list": ([1, 2, 3], "numpy"),
    }


@pytest.mark.parametrize("case", list(bad_arrays(np.zeros(10, evalt.EVENT_DTYPE))))
def test_bad_arrays_are_value_errors(tmp_path, events, case):
    array, message = bad_arrays(events)[case]
    with pytest.raises(ValueError, match=message):
        evalt.write_events(tmp_path / "e.csv", array)
    assert not (tmp_path / "e.csv").exists()


def test_outside_the_sensor_and_bad_extensions(tmp_path, events):
    with pytest.raises(ValueError, match="outside the 100x100 sensor"):
        evalt.write_events(tmp_path / "e.aedat4", events, resolution=(100, 100))
    with pytest.raises(ValueError, match="extension"):
        evalt.write_events(tmp_path / "e.bin", events)
    with pytest.raises(evalt.ConfigError):
        evalt.write_events(tmp_path / "e.aedat4", events, compression="gzip")


def test_file_errors_are_os_errors_with_where(tmp_path, tiny):
    with pytest.raises(OSError) as missing:
        evalt.read_events(tmp_path / "none.aedat4")
    assert isinstance(missing.value, evalt.InputError)
    assert missing.value.source.endswith("none.aedat4")
    cut = tmp_path / "cut.aedat4"
    cut.write_bytes((tiny / "events.aedat4").read_bytes()[:5000])
    with pytest.raises(evalt.InputError) as damaged:
        evalt.read_events(cut)
    assert damaged.value.unit == "byte" and damaged.value.position >= 0
    assert str(damaged.value).startswith(str(cut))
    salvaged = evalt.read_events(cut, salvage=True)
    assert len(salvaged) < 143307
    assert np.array_equal(evalt.read_events(cut, salvage=True, io_threads=3), salvaged)


def test_csv_line_errors_name_the_line(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x,y,p\n1,2,3,1\n2,x,3,1\n")
    with pytest.raises(evalt.InputError) as e:
        evalt.read_events(bad, resolution=(10, 10))
    assert e.value.unit == "line" and e.value.position == 3
