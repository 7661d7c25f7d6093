"""Bad input raises flatnav.InputError with the one-line message the CLI prints for it."""
import math
import subprocess

import pytest

import flatnav


def cli_problem(cli, *args, out_dir):
    """The CLI's one-line error for these arguments, without its "flatnav: " prefix."""
    done = subprocess.run([cli, "plan", *args, "--out", str(out_dir / "plan.csv")], capture_output=True, text=True)
    assert done.returncode == 2, done.stderr
    line = done.stderr.strip()
    assert line.startswith("flatnav: ") and "\n" not in line
    return line[len("flatnav: "):]


def test_a_missing_map_is_the_clis_message(cli, tmp_path):
    with pytest.raises(flatnav.InputError) as error:
        flatnav.plan("/no/such/map.yaml", (1, 1), (2, 2))
    assert str(error.value) == cli_problem(cli, "--map", "/no/such/map.yaml", "--start", "1,1", "--goal", "2,2",
                                           out_dir=tmp_path)


def test_a_start_off_the_map_and_a_bad_budget_are_the_clis_messages(cli, depot_yaml, tmp_path):
    with pytest.raises(flatnav.InputError) as error:
        flatnav.plan(depot_yaml, (-100, 1), (2, 2))
    expected = cli_problem(cli, "--map", depot_yaml, "--start", "-100,1", "--goal", "2,2", out_dir=tmp_path)
    assert str(error.value) == expected.replace("--start", "start")
    with pytest.raises(flatnav.InputError) as error:
        flatnav.plan(depot_yaml, (2.5, 2), (5, 2), time_budget_ms=-1)
    expected = cli_problem(cli, "--map", depot_yaml, "--start", "2.5,2", "--goal", "5,2", "--time-budget-ms", "-1",
                           out_dir=tmp_path)
    assert str(error.value) == expected.replace("--time-budget-ms", "time_budget_ms")


def test_malformed_files_and_values_raise_input_errors(tmp_path, depot_yaml):
    bad_yaml = tmp_path / "bad.yaml"
    bad_yaml.write_text("image: [unclosed\n")
    with pytest.raises(flatnav.InputError, match="bad.yaml"):
        flatnav.load_map(str(bad_yaml))
    bad_pgm = tmp_path / "map.yaml"
    (tmp_path / "map.pgm").write_bytes(b"P5\n10 10\n255\n" + b"\x00" * 7)  # too few pixels
    bad_pgm.write_text("image: map.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
                       "occupied_thresh: 0.65\nfree_thresh: 0.25\n")
    with pytest.raises(flatnav.InputError, match="map.pgm"):
        flatnav.load_map(str(bad_pgm))
    with pytest.raises(flatnav.InputError, match="start"):
        flatnav.plan(depot_yaml, (math.nan, 1), (2, 2))
    with pytest.raises(flatnav.InputError, match="planner"):
        flatnav.plan(depot_yaml, (2.5, 2), (5, 2), planner="dijkstra")
    with pytest.raises(flatnav.InputError, match="controller"):
        flatnav.run_trip(depot_yaml, (2.5, 2), (5, 2), controller="pid")
    with pytest.raises(flatnav.InputError, match="robot"):
        flatnav.Robot(str(tmp_path / "no_robot.yaml"))
    with pytest.raises(flatnav.InputError, match="duration_s"):
        flatnav.solve_segment(None, flatnav.Keyframe(0, flatnav.at_rest(0), flatnav.at_rest(0)),
                              flatnav.Keyframe(1, flatnav.at_rest(1), flatnav.at_rest(0)), -2.0)
    assert issubclass(flatnav.InputError, ValueError)
