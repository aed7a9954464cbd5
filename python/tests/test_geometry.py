"""load, halving_plane and cut on arrays and trimesh meshes: closed halves, the documented errors."""

import numpy as np
import pytest
import trimesh

import cutsim


def test_cut_of_an_icosphere_gives_watertight_halves_whose_volumes_sum_to_the_whole():
    m = trimesh.creation.icosphere(subdivisions=5)
    halves = cutsim.cut(m.vertices, m.faces)
    above, below = trimesh.Trimesh(*halves.above), trimesh.Trimesh(*halves.below)
    assert above.is_watertight and below.is_watertight
    assert above.is_winding_consistent and below.is_winding_consistent
    assert above.volume > 0 and below.volume > 0, "outward"
    assert above.volume + below.volume == pytest.approx(m.volume, rel=1e-12)
    assert halves.volume_above == pytest.approx(above.volume, rel=1e-12)
    assert halves.volume_below == pytest.approx(below.volume, rel=1e-12)
    assert halves.plane.re_v_pct < 1e-9
    assert [l.kind for l in halves.loops] == ["outer"]
    n, d = halves.plane.normal, halves.plane.offset
    assert np.all(above.vertices @ n >= d - 1e-12) and np.all(below.vertices @ n <= d + 1e-12)
    assert halves.above[0].dtype == np.float64 and halves.above[1].dtype == np.int64


def test_cut_takes_a_trimesh_a_plane_or_normal_and_offset():
    m = trimesh.creation.box(extents=(2.0, 1.0, 1.0))
    given = cutsim.cut(m, plane=([2.0, 0.0, 0.0], 1.0))  # 2x = 1: x = 0.5, the normal made unit
    assert given.plane.offset == pytest.approx(0.5) and list(given.plane.normal) == [1.0, 0.0, 0.0]
    assert given.volume_above == pytest.approx(0.5) and given.volume_below == pytest.approx(1.5)
    assert given.cap_area == pytest.approx(1.0)
    again = cutsim.cut(m.vertices, m.faces, cutsim.Plane([1, 0, 0], 0.5))
    assert again.volume_above == given.volume_above
    # int32 faces and float32 vertices are converted.
    small = cutsim.cut(m.vertices.astype(np.float32), m.faces.astype(np.int32))
    assert small.volume == pytest.approx(2.0)


def test_a_solid_is_prepared_once_and_cuts_as_its_arrays_do():
    m = trimesh.creation.icosphere(subdivisions=4)
    solid = cutsim.Solid(m)
    assert solid.closed and not solid.repaired and solid.shells == 1 and solid.up == "z"
    assert solid.volume == pytest.approx(m.volume, rel=1e-12)
    for plane in [None, ([1, 2, 3], 0.1), cutsim.Plane([0, 0, 1], -0.5)]:
        mine, theirs = cutsim.cut(solid, plane=plane), cutsim.cut(m.vertices, m.faces, plane)
        for a, b in zip(mine.above + mine.below, theirs.above + theirs.below):
            assert np.array_equal(a, b)
        assert (mine.volume_above, mine.cap_area) == (theirs.volume_above, theirs.cap_area)
    assert cutsim.halving_plane(solid).offset == cutsim.halving_plane(m).offset
    # A solid is a mesh like any other: evaluate takes it too.
    assert cutsim.evaluate(solid, name="ball", no_robot=True)["object"] == "ball"


def test_halving_plane_by_each_method():
    m = trimesh.creation.box(extents=(3.0, 2.0, 1.0))
    exact = cutsim.halving_plane(m)
    assert abs(exact.normal[0]) == pytest.approx(1.0), "across the longest direction"
    assert exact.evaluations > 0 and exact.re_v_pct < 1e-9
    along = cutsim.halving_plane(m.vertices, m.faces, method="normal:0,0,2")
    assert list(along.normal) == [0.0, 0.0, 1.0] and along.offset == pytest.approx(0.0, abs=1e-15)
    boxed = cutsim.halving_plane(m, method="box", seed=7)
    assert boxed.re_v_pct < 1.0
    with pytest.raises(ValueError, match="^unknown plane method 'best'; use exact, box, robot or normal:x,y,z$"):
        cutsim.halving_plane(m, method="best")
    # The robot's plane is chosen by its plans: evaluate makes them.
    with pytest.raises(ValueError, match="plane='robot'"):
        cutsim.halving_plane(m, method="robot")


def test_load_repairs_as_eval_does_and_warns(root):
    with pytest.warns(cutsim.MeshWarning) as warned:
        teapot = cutsim.load(root / "objects" / "teapot.obj")
    assert [str(w.message) for w in warned] == teapot.warnings
    assert teapot.warnings[0].startswith("open mesh: filled 6 holes")
    assert teapot.repaired and not teapot.closed and teapot.up == "z"
    repaired = trimesh.Trimesh(teapot.vertices, teapot.faces, process=False)
    assert repaired.is_watertight and repaired.volume == pytest.approx(teapot.volume, rel=1e-12)
    # Its volume is the one eval's row reports.
    row = cutsim.evaluate(root / "objects" / "teapot.obj", no_robot=True)
    assert row["volume"] == teapot.volume and row["warnings"] == teapot.warnings
    # A loaded solid cuts as it is.
    assert cutsim.cut(teapot).volume == pytest.approx(teapot.volume, rel=1e-12)


def test_bad_input_raises_the_documented_exception_with_the_documented_message(tmp_path):
    with pytest.raises(cutsim.MeshError, match="^missing.obj: file not found; check the path$"):
        cutsim.load("missing.obj")
    sheet = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], [[0, 1, 2], [1, 3, 2]])
    with pytest.raises(cutsim.MeshError, match=r"^not a closed solid: an open surface with 4 boundary edges in 1 loops, "):
        cutsim.cut(sheet)
    m = trimesh.creation.icosphere(subdivisions=2)
    with pytest.raises(cutsim.CutError) as e:
        cutsim.cut(m, plane=([0, 0, 1], 5.0))
    assert str(e.value) == (
        "the plane 0.000000x + 0.000000y + 1.000000z = 5.000000 leaves the above side empty; "
        "give a plane that crosses the object"
    )
    assert isinstance(e.value, cutsim.Error)
    with pytest.raises(cutsim.MeshError, match=r"^vertex 1 has a non-finite coordinate \(NaN, 0, 0\)"):
        cutsim.cut([[np.nan, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    with pytest.raises(ValueError, match=r"^faces\[1\] has vertex index 12, but the vertices are numbered 0 to 11$"):
        cutsim.cut(m.vertices[:12], [[0, 1, 2], [0, 1, 12]])
    with pytest.raises(ValueError, match=r"^faces\[0\] has vertex index -1"):
        cutsim.cut(m.vertices, [[-1, 1, 2]])
    with pytest.raises(ValueError, match=r"^vertices must have 3 columns, not 2"):
        cutsim.cut(m.vertices[:, :2], m.faces)
    with pytest.raises(TypeError, match="^give vertices and faces, or one object with .vertices and .faces"):
        cutsim.cut(m.vertices)
    with pytest.raises(ValueError, match="^a plane needs a finite, non-zero normal"):
        cutsim.cut(m, plane=([0, 0, 0], 1.0))


def test_help_explains_each_function():
    for function, phrase in [
        (cutsim.load, "repairs it as `cutsim eval` does"),
        (cutsim.halving_plane, "halves the solid's volume"),
        (cutsim.cut, "two closed halves"),
        (cutsim.evaluate, "the same keys and values as"),
        (cutsim.evaluate_many, "pandas.DataFrame(rows)"),
    ]:
        assert phrase in " ".join(function.__doc__.split()), function.__name__
    assert "cutsim.Plane" in cutsim.cut.__doc__
