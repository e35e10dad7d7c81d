"""Issue #13, a newcomer's list: one test per bullet, named after it.

Every test here failed on commit a048c8a (before the fixes) and passes after;
where a test asserts a number, the comment beside it says where it comes from.
"""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys
from dataclasses import dataclass

import numpy as np
import pytest

import clawlike
from clawlike import Problem, parameter
from clawlike.boundaries import Wall
from clawlike.cli import build_parser, main
from clawlike.errors import ClawlikeInputError
from clawlike.progress import progress_bar

#: Smallest normal double (IEEE 754 binary64): nonzero values below it are subnormal.
SMALLEST_NORMAL = 2.2250738585072014e-308


def subnormal_count(values: np.ndarray) -> int:
    return int(((values != 0) & (np.abs(values) < SMALLEST_NORMAL)).sum())


# -- wrong or surprising results without a word ----------------------------------------------
def test_subnormals_are_flushed_to_zero_in_the_state():
    # at a048c8a this run stored 23 subnormal depths (dx = 1 mm: 21, the count)
    result = clawlike.run("sedimenting-collapse", dx=0.01)
    assert subnormal_count(result.frames_q) == 0
    assert subnormal_count(result.frames_aux) == 0
    assert (result.frames_q[:, 0] > 0).any()  # the flush did not wipe the material


@clawlike.register_problem("negative-pond")
@dataclass(frozen=True)
class NegativePond(Problem):
    """Still water with one cell of negative depth (a user's mistake)."""

    depth: float = parameter(-1.0, units="m", help="depth of the bad cells")
    defaults = {"solver": "hydrostatic-hll", "nx": 20, "t_final": 0.1}

    def domain(self):
        return 0.0, 1.0

    def solver_parameters(self):
        return {"g": 9.81, "dry_tolerance": 1e-6}

    def initial_state(self, grid):
        h = np.ones(grid.num_cells)
        h[5:8] = self.depth
        return np.array([h, np.zeros_like(h)]), np.zeros((1, grid.num_cells))

    def boundaries(self):
        return Wall(reflect=(1,)), Wall(reflect=(1,))


def test_negative_initial_depth_is_refused_with_exit_2(capsys):
    assert main(["run", "negative-pond", "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert "initial h is negative in 3 cells" in err and len(err.splitlines()) == 1
    assert main(["run", "negative-pond", "--set", "depth=0", "--quiet"]) == 0  # dry is fine


# -- messages and interfaces -------------------------------------------------------------------
class Undecorated(NegativePond):  # no @dataclass: amp is not a field
    amp: float = parameter(0.1, units="m", help="hump")


def test_subclass_without_dataclass_gets_a_clear_message():
    with pytest.raises(ClawlikeInputError, match=r"Undecorated declares parameters \(amp\) but "
                       r"is not a dataclass: decorate it with @dataclass\(frozen=True\)"):
        clawlike.run(Undecorated, amp=0.2)
    with pytest.raises(ClawlikeInputError, match="is not a dataclass"):
        clawlike.run(Undecorated)


@dataclass(frozen=True)
class OnlyQ(NegativePond):
    def initial_state(self, grid):
        return np.ones((2, grid.num_cells))


def test_initial_state_returning_only_q_says_what_to_return():
    with pytest.raises(ClawlikeInputError, match=r"OnlyQ.initial_state must return a pair "
                       r"\(q, aux\).*it returned an array of shape \(2, 20\)"):
        clawlike.run(OnlyQ)


def test_parameter_names_has_a_docstring():
    doc = Problem.parameter_names.__doc__ or ""
    assert "Returns" in doc and "--set" in doc


def run_cli(*argv: str, stdout=subprocess.PIPE) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "clawlike.cli", *argv], stdout=stdout,
                          stderr=subprocess.PIPE, text=True, timeout=120)


@pytest.mark.parametrize("argv", [["show", "larrieu-collapse"],
                                  ["run", "dam-break", "--nx", "20", "--json"]])
def test_closed_stdout_pipe_ends_quietly(argv):
    # `clawlike show larrieu-collapse | head`: the reader is gone before anything is written
    read, write = os.pipe()
    os.close(read)
    try:
        done = run_cli(*argv, stdout=write)
    finally:
        os.close(write)
    assert "Traceback" not in done.stderr and "BrokenPipeError" not in done.stderr
    assert done.returncode == 141  # 128 + SIGPIPE, as the shell reports for `cat`


def test_info_json_is_valid_json(tmp_path, capsys):
    path = tmp_path / "dam.nc"
    assert main(["run", "dam-break", "--nx", "20", "--set", "frames=1", "-o", str(path),
                 "--quiet"]) == 0
    assert main(["info", str(path), "--json"]) == 0
    text = capsys.readouterr().out

    def refuse(name):
        raise ValueError(f"{name} is not JSON")

    info = json.loads(text, parse_constant=refuse)  # Infinity/NaN raise
    assert info["settings"]["dt_max"] is None  # dt_max = inf (the default) has no JSON form


def test_nx_or_dx_on_the_command_line_overrides_a_scene_or_stored_grid(tmp_path, capsys):
    scene = tmp_path / "dx.toml"
    scene.write_text("dx = 0.02\nt_final = 0.1\n")
    assert main(["run", "sedimenting-collapse", "--config", str(scene), "--nx", "25",
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["cells"] == 25
    stored = tmp_path / "dam.nc"
    assert main(["run", "dam-break", "--dx", "0.5", "--set", "frames=1", "-o", str(stored),
                 "--quiet"]) == 0
    assert main(["run", "--from", str(stored), "--nx", "40", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["cells"] == 40
    assert main(["run", "--from", str(stored), "--set", "dx=1", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["cells"] == 10  # (5 - -5) / 1
    assert main(["run", "dam-break", "--nx", "10", "--set", "dx=1"]) == 2  # both given: an error


def test_output_that_is_not_nc_is_refused(tmp_path, capsys):
    assert main(["run", "dam-break", "--nx", "20", "-o", str(tmp_path / "out.txt")]) == 2
    assert "ending in .nc" in capsys.readouterr().err
    assert not (tmp_path / "out.txt").exists()


def subcommand_parsers():
    """The top-level parser and every subcommand's parser, the studies' built in full."""
    from clawlike.cli import EXTRA_COMMANDS

    def choices(parser):
        return next(a for a in parser._actions if a.dest == "command").choices

    parser = build_parser()
    commands = dict(choices(parser))
    for name in EXTRA_COMMANDS:
        commands[name] = choices(build_parser(name))[name]
    return parser, commands


def test_every_argument_of_every_subcommand_has_help():
    _, commands = subcommand_parsers()
    assert {"run", "show", "info", "plot", "convergence", "sweep", "scaling"} <= set(commands)
    missing = [f"{name} {action.option_strings or action.dest}"
               for name, sub in commands.items() for action in sub._actions
               if not action.help]
    assert missing == []


def test_top_level_description_has_no_restructuredtext():
    parser, commands = subcommand_parsers()
    for text in [parser.format_help(), *(sub.format_help() for sub in commands.values())]:
        for markup in ("``", ":class:", ":func:", ":meth:", "`~"):
            assert markup not in text


def test_progress_bars_only_when_stderr_is_a_terminal(monkeypatch):
    import tqdm

    made = []

    class Recorder(tqdm.tqdm):
        def __init__(self, *args, **kwargs):
            made.append(kwargs.get("file"))
            super().__init__(*args, **kwargs)

    monkeypatch.setattr(tqdm, "tqdm", Recorder)
    clawlike.run("dam-break", nx=20, t_final=0.1, frames=1, progress=True)  # stderr: captured
    assert made == []  # no bar on a stream that is not a terminal

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    bar = progress_bar(1.0, True, stream=Terminal())
    assert bar is not None and made  # on a terminal there is one
    bar.close()


def test_burgers_mass_has_the_units_of_an_integral_over_x():
    result = clawlike.run("burgers", nx=20, t_final=0.1, frames=1)
    assert result.diagnostics["mass"][1] == "m"  # ∫ q dx with q dimensionless ("1") and x in m
    water = clawlike.run("dam-break", nx=20, t_final=0.1, frames=1)
    assert water.diagnostics["mass"][1] == "m2"  # ∫ h dx


# -- figures -------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def figure_files(tmp_path_factory):
    """A dam break (exact solution), an acoustic pulse and a collapse (no exact solution)."""
    folder = tmp_path_factory.mktemp("figures")
    runs = {"dam-break": ["--nx", "80", "--set", "frames=4"],
            "acoustics": ["--nx", "40", "--set", "frames=3"],
            "sedimenting-collapse": ["--dx", "0.02", "--set", "output_times=0.2,0.4,1"]}
    paths = {}
    for problem, args in runs.items():
        paths[problem] = folder / f"{problem}.nc"
        assert main(["run", problem, *args, "-o", str(paths[problem]), "--quiet"]) == 0
    return paths


def standard_figure(path, **kwargs):
    fig = clawlike.open_run(path).claw.plot(**kwargs)
    fig.canvas.draw()
    return fig


def panel_titles(fig) -> list[str]:
    return [ax.get_title(loc="left") for ax in fig.axes if ax.get_title(loc="left")]


def test_plot_overlays_the_exact_solution(figure_files):
    from clawlike.exact import dam_break

    for problem in ("dam-break", "acoustics"):
        fig = standard_figure(figure_files[problem])
        exact = [line for ax in fig.axes for line in ax.get_lines()
                 if line.get_linestyle() == ":" and line.get_color() == "black"]
        assert len(exact) >= 4, problem  # one per drawn time (and per panel)
    fig = standard_figure(figure_files["dam-break"])
    last = fig.axes[-2]  # elevation panel of the last time, t = 2 s
    line = next(li for li in last.get_lines() if li.get_label() == "exact solution")
    x, y = line.get_xdata(), line.get_ydata()
    assert np.allclose(y, dam_break(x, 2.0, 3.0, 1.0, 1.0, 0.0)[0])  # Stoker: h + b with b = 0


def test_plot_has_a_velocity_panel_for_shallow_water(figure_files):
    fig = standard_figure(figure_files["dam-break"])
    velocity = [ax for ax in fig.axes if ax.get_ylabel() == "u [m s-1]"]
    assert len(velocity) == len(panel_titles(fig)) == 4  # 4 of the frames 0, 0.5, ..., 2 s
    # a property, not a tolerance: a dam break's middle state moves (Stoker's exact
    # u_m > 0.5 m/s: for the default depths 3 m / 1 m, u_m = 2.33 m/s), so a panel shows it
    assert any(np.nanmax(li.get_ydata()) > 0.5 for ax in velocity for li in ax.get_lines())


def test_plot_times_chooses_the_frames(figure_files, tmp_path, capsys):
    fig = standard_figure(figure_files["dam-break"], times=[0.5, 1.5])
    assert panel_titles(fig) == ["t = 0.5 s", "t = 1.5 s"]
    figure = tmp_path / "two.png"
    path = str(figure_files["dam-break"])
    assert main(["plot", path, "--times", "0.5,1.5", "-o", str(figure)]) == 0
    assert figure.exists()
    assert main(["plot", path, "--times", "7", "-o", str(tmp_path / "late.png")]) == 2
    assert "the file holds t = 0 .. 2 s" in capsys.readouterr().err


def data_extents(fig):
    """Display-space bounding boxes of the axes (where the data are drawn)."""
    return [ax.get_window_extent() for ax in fig.axes]


def test_legends_are_off_the_data(figure_files):
    for problem, path in figure_files.items():
        fig = standard_figure(path)
        legends = [*fig.legends, *(ax.get_legend() for ax in fig.axes if ax.get_legend())]
        assert legends, problem
        renderer = fig.canvas.get_renderer()
        for legend in legends:
            box = legend.get_window_extent(renderer)
            for ax in fig.axes:
                assert not box.overlaps(ax.get_window_extent()), problem
                for line in ax.get_lines():
                    if not np.isfinite(line.get_xydata()).all(axis=1).any():
                        # nothing drawn (e.g. no flowing cell left in the collapse's last
                        # frame): its null extent would "overlap" everything
                        continue
                    assert not box.overlaps(line.get_window_extent(renderer)), problem


def test_t0_panel_only_when_it_says_something(figure_files):
    # the dam break starts as a 2 m step: t = 0 says something
    assert panel_titles(standard_figure(figure_files["dam-break"]))[0] == "t = 0 s"
    # the raining column starts as 9 mm in the lock while the run reaches 0.3 m: left out
    titles = panel_titles(standard_figure(figure_files["sedimenting-collapse"]))
    assert "t = 0 s" not in titles and titles[0] == "t = 0.2 s"
    asked = panel_titles(standard_figure(figure_files["sedimenting-collapse"], times=[0, 0.4]))
    assert asked == ["t = 0 s", "t = 0.4 s"]  # unless asked for


def test_plot_animate_reuses_the_artists(figure_files, tmp_path, monkeypatch):
    from matplotlib.figure import Figure
    from PIL import Image

    draws = []
    original = Figure.draw
    monkeypatch.setattr(Figure, "draw", lambda self, renderer: (draws.append(1),
                                                                original(self, renderer)))
    gif = tmp_path / "anim.gif"
    assert main(["plot", str(figure_files["dam-break"]), "--animate", str(gif)]) == 0
    with Image.open(gif) as image:
        assert image.n_frames == 5  # every frame of the file
    assert len(draws) == 1  # the background once; the frames redraw only the moving artists


def test_plot_animate_does_not_rewrite_the_png_and_plot_o_refuses_to_replace(
        figure_files, tmp_path, capsys):
    path = str(figure_files["acoustics"])
    default_png = figure_files["acoustics"].with_suffix(".png")
    assert main(["plot", path, "--animate", str(tmp_path / "a.gif")]) == 0
    assert not default_png.exists()  # --animate alone writes the animation only
    figure = tmp_path / "fig.png"
    figure.write_bytes(b"keep me")
    assert main(["plot", path, "-o", str(figure)]) == 2
    assert "add --overwrite" in capsys.readouterr().err and figure.read_bytes() == b"keep me"
    assert main(["plot", path, "--animate", str(tmp_path / "a.gif")]) == 2  # the gif exists
    assert main(["plot", path, "-o", str(figure), "--overwrite"]) == 0
    assert figure.read_bytes()[:4] == b"\x89PNG"


def test_dam_break_figure_speaks_of_water(figure_files):
    from clawlike.plotting import shallow_labels

    labels = shallow_labels(clawlike.open_run(figure_files["dam-break"]))
    assert labels["h"] == "depth h" and labels["b"] == "bed b"
    fig = standard_figure(figure_files["dam-break"])
    texts = [t.get_text() for legend in fig.legends for t in legend.get_texts()]
    assert not any("deposit" in t or "flowing" in t for t in texts)
    granular = shallow_labels(clawlike.open_run(figure_files["sedimenting-collapse"]))
    assert granular["h"] == "flowing thickness h" and granular["b"] == "deposit and bed b"


# -- the README's examples run as written ------------------------------------------------------
def readme_commands() -> list[list[str]]:
    """The ``.venv/bin/clawlike ...`` commands of the README's sh blocks, in order.

    (The ``clawlike ...`` lines of the collapse section are left to the benchmarks: the
    Pouliquen run alone takes about 27 s of CPU.)
    """
    import re
    import shlex
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    commands = []
    for block in re.findall(r"```sh\n(.*?)```", text, flags=re.S):
        for line in block.splitlines():
            for part in line.split("#")[0].split("&&"):
                words = shlex.split(part)
                if words and words[0] == ".venv/bin/clawlike":
                    commands.append(words[1:])
    return commands


def test_readme_commands_run_as_written(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)  # they write collapse.nc, dry.nc, collapse.png
    commands = readme_commands()
    assert ["info", "collapse.nc"] in commands and len(commands) >= 6
    for argv in commands:
        assert main(argv) == 0, argv
        capsys.readouterr()
    assert (tmp_path / "collapse.png").read_bytes()[:4] == b"\x89PNG"


def test_water_problems_are_described_in_water_words(figure_files):
    water = clawlike.open_run(figure_files["dam-break"])
    assert water["h"].attrs["long_name"] == "water depth"
    assert water["b"].attrs["long_name"] == "bed elevation"
    granular = clawlike.open_run(figure_files["sedimenting-collapse"])
    assert granular["h"].attrs["long_name"] == "thickness of the flowing layer"
    assert granular["b"].attrs["long_name"] == "bed elevation, including the deposit"
