"""evaluate and evaluate_many give the command line's rows."""

import json
import subprocess

import pandas as pd
import pytest

import cutsim
from conftest import cli_binary


def is_timing(key):
    return key.endswith("_ms")


def without_timings(row):
    return {k: v for k, v in row.items() if not is_timing(k)}


def cli_rows(folder):
    return json.loads((folder / "metrics.json").read_text())["objects"]


def test_evaluate_gives_the_command_lines_row(cli_results, at_root):
    cli = {row["object"]: row for row in cli_rows(cli_results)}
    row = cutsim.evaluate("objects/bunny.obj")
    assert list(row) == list(cli["bunny"]), "the keys and their order are metrics.json's"
    assert without_timings(row) == without_timings(cli["bunny"])
    assert row["status"] == "ok" and row["targets"] > 0


def test_the_robots_choice_of_plane_is_the_command_lines(at_root, tmp_path):
    # `plane="robot"` as `--plane robot`: the same row, and the gain over the exact plane in it.
    cli = tmp_path / "cli"
    subprocess.run([cli_binary(), "eval", "objects/teapot.obj", "--plane", "robot", "--out", cli, "--quiet"], check=True)
    theirs = cli_rows(cli)[0]
    mine = cutsim.evaluate("objects/teapot.obj", plane="robot")
    assert without_timings(mine) == without_timings(theirs)
    assert mine["plane_method"] == "robot" and mine["plane_planned"] >= 2
    assert mine["feasible_pct"] > mine["exact_plane_feasible_pct"]
    with pytest.raises(ValueError, match="--no-robot"):
        cutsim.evaluate("objects/teapot.obj", plane="robot", no_robot=True)


def test_evaluate_many_gives_the_command_lines_rows(cli_results, at_root):
    objects = sorted(str(p.relative_to(at_root)) for p in (at_root / "objects").glob("*.obj"))
    rows = cutsim.evaluate_many(objects, progress=False)
    cli = cli_rows(cli_results)
    assert [r["object"] for r in rows] == [r["object"] for r in cli]
    for mine, theirs in zip(rows, cli):
        assert without_timings(mine) == without_timings(theirs), mine["object"]


def csv_cell(value):
    """A value as metrics.csv writes it (docs/columns.md): empty text and lists are "-", a list's
    items are joined by "; ", a record in a list is key=value pairs (pandas reads true/false as
    booleans and numbers as numbers)."""
    if value is None:
        return None
    if isinstance(value, list):
        return "; ".join(csv_cell(v) for v in value) if value else "-"
    if isinstance(value, dict):
        return " ".join(f"{k}={csv_cell(v)}" for k, v in value.items())
    if isinstance(value, str):
        return value if value else "-"
    return value


def test_a_dataframe_of_the_rows_is_the_csv_table(at_root, tmp_path):
    with pytest.warns(UserWarning, match="^skipped 1 file: 1 .md$"):
        rows = cutsim.evaluate_many("objects", progress=False, no_robot=True)
    frame = pd.DataFrame(rows)
    cli = tmp_path / "cli_no_robot"
    subprocess.run([cli_binary(), "eval", "objects", "--no-robot", "--out", cli, "--quiet"], check=True)
    table = pd.read_csv(cli / "metrics.csv", keep_default_na=False, na_values=[""])
    assert list(frame.columns) == list(table.columns)
    assert len(frame) == len(table)
    for column in frame.columns:
        if is_timing(column):
            continue
        for k, (mine, theirs) in enumerate(zip(frame[column], table[column])):
            mine = csv_cell(mine)
            if mine is None or (isinstance(mine, float) and pd.isna(mine)):
                assert pd.isna(theirs), (column, k, theirs)
            elif isinstance(theirs, str) and not isinstance(mine, str):
                assert str(mine) == theirs, (column, k)
            else:
                assert mine == theirs, (column, k, mine, theirs)


def test_settings_are_the_command_lines_flags(at_root):
    row = cutsim.evaluate("objects/cube.obj", no_robot=True, plane="normal:0,0,1")
    assert row["plane_method"] == "normal:0,0,1"
    assert row["targets"] is None, "no robot stage"
    assert abs(row["plane_nz"]) == 1.0
    turned = cutsim.evaluate("objects/cube.obj", positioner="turntable", max_tilt=20, at=(0.3, 0.0, 0.3))
    assert turned["positioner"] == "turntable"


def test_program_writes_the_cells_programs_beside_the_exported_files(at_root, tmp_path):
    cutsim.evaluate("objects/cube.obj", export=str(tmp_path), program="auto,ros")
    module = (tmp_path / "cube.mod").read_text()
    assert module.startswith("MODULE cut_cube\n") and module.endswith("ENDMODULE\n")
    assert (tmp_path / "cube.trajectory.yaml").read_text().count("- positions: ") > 100
    assert not (tmp_path / "cube.script").exists(), "URScript only when asked (or for a UR arm)"
    with pytest.raises(ValueError, match="--export"):
        cutsim.evaluate("objects/cube.obj", program="ros")
    with pytest.raises(ValueError, match="^--program: rapid needs a spherical-wrist arm"):
        cutsim.evaluate("objects/cube.obj", export=str(tmp_path), program="rapid", robot="ur5e")


def test_tool_offset_mounts_the_needle_as_the_command_line_does(at_root, tmp_path):
    cutsim.evaluate("objects/cube.obj", export=str(tmp_path), tool_offset=(0.02, -0.01, 0.0), placement="fixed")
    module = (tmp_path / "cube.mod").read_text()
    assert "tooldata tNeedle := [TRUE, [[20.000000, -10.000000, 150.000000], " in module
    turned = "^invalid value '0,0,0,90,0,0' for '--tool-offset .*turned 90.0° from the flange axis"
    with pytest.raises(ValueError, match=turned):
        cutsim.evaluate("objects/cube.obj", tool_offset="0,0,0,90,0,0")


def test_bad_settings_raise_value_error_with_the_command_lines_message(at_root):
    with pytest.raises(ValueError) as e:
        cutsim.evaluate("objects/cube.obj", max_tilt=95)
    assert str(e.value) == "invalid value '95' for '--max-tilt <MAX_TILT>': 95 is not an angle from 0 to 90 degrees"
    with pytest.raises(ValueError, match="^unknown setting max_tilts; the settings are: "):
        cutsim.evaluate("objects/cube.obj", max_tilts=5)
    with pytest.raises(ValueError, match="^out is not a setting of an evaluation"):
        cutsim.evaluate_many(["objects/cube.obj"], out="results")
    with pytest.raises(ValueError, match="^no_robot is a switch: give True or False$"):
        cutsim.evaluate("objects/cube.obj", no_robot="yes")
    with pytest.raises(ValueError, match="^--units mm says what one file unit is"):
        cutsim.evaluate("objects/cube.obj", units="mm")
    with pytest.raises(ValueError, match="^jobs must be at least 1$"):
        cutsim.evaluate_many(["objects/cube.obj"], jobs=0)
    with pytest.raises(ValueError, match=r"^no mesh files \(.obj, .stl, .ply, .off, .gltf, .glb\) in docs; "):
        cutsim.evaluate_many("docs")


def test_a_failed_object_raises_by_its_stage_and_carries_its_row(tmp_path):
    sheet = tmp_path / "sheet.obj"
    sheet.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n")
    with pytest.raises(cutsim.MeshError) as e:
        cutsim.evaluate(sheet)
    assert e.value.row["status"] == "error" and e.value.row["error_stage"] == "load"
    assert str(e.value) == e.value.row["error"] and str(e.value).startswith(f"{sheet}: ")
    # A batch never stops for one bad file: its row says why.
    rows = cutsim.evaluate_many([sheet, "missing.obj"], progress=False, no_robot=True)
    assert [r["status"] for r in rows] == ["error", "error"]
    assert rows[1]["error"] == "missing.obj: file not found; check the path"
