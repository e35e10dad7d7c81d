"""Bad input everywhere a user reaches it: one-line messages, exit status 2, no traceback.

The same mistakes through the Python API raise ``ClawlikeInputError`` (a
``ValueError``) with the same message.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

import clawlike
from clawlike.cli import main
from clawlike.errors import ClawlikeInputError, NonFiniteStateError
from clawlike.problems.simple import SmoothAdvection
from clawlike.source_base import SourceTerm

# (arguments, a fragment the one-line message must contain)
BAD_COMMANDS = [
    (["run", "dam-brake"], "did you mean 'dam-break'"),
    (["show", "nosuch"], "unknown problem 'nosuch'"),
    (["run"], "needs a PROBLEM"),
    (["run", "dam-break", "--solver", "rooe"], "did you mean 'roe'"),
    (["run", "dam-break", "--limiter", "superbe"], "did you mean 'superbee'"),
    (["run", "dam-break", "--set", "h_lft=2"], "did you mean 'h_left'"),
    (["run", "dam-break", "--set", "h_left=abc"], "h_left must be a number"),
    (["run", "dam-break", "--set", "h_left=-1"], "h_left must be > 0.0"),
    (["run", "dam-break", "--set", "h_left=nan"], "h_left must be finite"),
    (["run", "dam-break", "--set", "g=inf"], "g must be finite"),
    (["run", "dam-break", "--set", "h_right=5"], "must be below h_left"),
    (["run", "dam-break", "--set", "x_dam=9"], "must lie inside"),
    (["run", "dam-break", "--set", "lower=10"], "lower (10.0) must be below upper (5.0)"),
    (["run", "dam-break", "--nx", "0"], "nx must be at least 1"),
    (["run", "dam-break", "--set", "nx=2.5"], "nx must be an integer"),
    (["run", "dam-break", "--dx", "-0.1"], "dx must be positive"),
    (["run", "dam-break", "--set", "nx=10", "--set", "dx=0.1"], "nx or dx, not both"),
    (["run", "dam-break", "--set", "order=3"], "order must be 1 or 2"),
    (["run", "dam-break", "--order", "3"], "invalid choice"),
    (["run", "dam-break", "--set", "cfl=1.5"], "cfl must be in (0, cfl_max"),
    (["run", "dam-break", "--set", "cfl=0"], "cfl must be in (0, cfl_max"),
    (["run", "dam-break", "--set", "cfl=0.95", "--set", "cfl_max=0.9"], "cfl must be in"),
    (["run", "dam-break", "--set", "cfl_max=2"], "cfl_max must be in (0, 1]"),
    (["run", "dam-break", "--set", "dt_max=0"], "dt_max must be positive"),
    (["run", "dam-break", "--set", "t_final=-1"], "t_final must be positive"),
    (["run", "dam-break", "--set", "frames=0"], "frames must be at least 1"),
    (["run", "dam-break", "--set", "output_times=0.5,0.2"], "output_times must be increasing"),
    (["run", "dam-break", "--set", "output_times=a,b"], "output_times must be a list"),
    (["run", "dam-break", "--set", "splitting=strng"], "did you mean 'strang'"),
    (["run", "dam-break", "--set", "integrator=rk3"], "unknown integrator"),
    (["run", "dam-break", "--set", "kernel=gpu"], "kernel must be compiled or numpy"),
    (["run", "dam-break", "--set", "h_left"], "--set expects key=value"),
    (["run", "lake-at-rest", "--set", "dry_island=maybe"], "dry_island must be true or false"),
    (["run", "dam-break", "--config", "/nonexistent/scene.toml"], "cannot read config"),
    (["run", "dam-break", "--resume"], "--resume needs -o"),
    (["run", "dam-break", "--nx", "ten"], "invalid int value"),
    (["frobnicate"], "invalid choice"),
    (["run", "sedimenting-collapse", "--set", "a=0"], "a must be > 0.0"),
    (["run", "sedimenting-collapse", "--set", "a=-3"], "a must be > 0.0"),
    (["run", "sedimenting-collapse", "--set", "mu=-0.1"], "mu must be >= 0.0"),
    (["run", "sedimenting-collapse", "--set", "Ls=-1"], "Ls must be >= 0.0"),
    (["run", "sedimenting-collapse", "--set", "x0=-1"], "x0 must be > 0.0"),
    (["run", "sedimenting-collapse", "--set", "length=0"], "length must be > 0.0"),
    (["run", "sedimenting-collapse", "--set", "wedge=curvy"], "did you mean 'curved'"),
    (["run", "sedimenting-collapse", "--set", "friction=pouliqen"], "did you mean 'pouliquen'"),
    (["run", "sedimenting-collapse", "--set", "rain_momentum=perhaps"], "must be true or false"),
    (["run", "sedimenting-collapse", "--set", "mu=inf"], "mu must be finite"),
    (["run", "mangeney", "--set", "theta=95"], "theta must be <= 89.0"),
    (["run", "sedimenting-collapse", "--set", "a=0.05"], "a must exceed 0.1"),
    (["run", "sedimenting-collapse", "--solver", "acoustics"], "solves for pressure"),
    (["run", "sedimenting-collapse", "--solver", "roe"], "ignores the b field"),
    (["run", "lake-at-rest", "--solver", "hlle"], "ignores the b field"),
    (["info", "/nonexistent/run.nc"], "no such file"),
    (["plot", "/nonexistent/run.nc"], "no such file"),
    (["run", "--from", "/nonexistent/run.nc"], "no such file"),
    (["run", "dam-break", "-o", "/nonexistent/dir/out.nc"], "does not exist"),
    (["convergence", "dam-break", "--nx", "10,abc"], "--nx expects a comma list"),
    # without an exact solution the study is a self-convergence one (issue #10), which needs
    # three nested grids
    (["convergence", "lake-at-rest", "--nx", "10,20"], "at least three grids"),
    (["convergence", "dam-break", "--nx", "10,10"], "--nx has repeated values"),
    (["convergence", "dam-break", "--nx", "10,20", "--component", "hv"], "did you mean 'h'"),
    (["convergence", "dam-break", "--nx", "10,20", "--component", "7"], "out of range"),
    (["convergence", "dam-break", "--nx", "10,20", "--set", "nx=5"], "the grids of a"),
    (["convergence", "dam-break", "--nx", "10,20", "-o", "/nonexistent/t.csv"], "cannot write"),
    (["convergence", "dam-break", "--nx", "10,20", "-o", "table.txt"], "as .csv or .nc"),
    (["convergence", "dam-break", "--nx", "10,20", "--figure", "/nonexistent/f.png"],
     "cannot write"),
    (["convergence", "dam-break", "--nx", "10,20", "--figure", "wp.pgn"], "unknown format"),
    (["sweep", "dam-break", "--vary", "h_left=2,3", "--workers", "0"], "must be at least 1"),
    (["sweep", "dam-break", "--vary", "h_left=2,3", "--figure", "/nonexistent/f.png"],
     "cannot write"),
    (["scaling", "--a", "3,5", "--figure", "/nonexistent/s.png"], "cannot write"),
    (["scaling", "--a", "3,5", "--set", "a=4"], "given by --a"),
]


@pytest.mark.parametrize(("argv", "fragment"), BAD_COMMANDS,
                         ids=[" ".join(a) for a, _ in BAD_COMMANDS])
def test_cli_rejects_bad_input_with_one_line(argv, fragment, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err


@pytest.mark.parametrize(("text", "fragment"), [
    ("h_left = [1, 2\n", "malformed TOML"),
    ("h_lft = 2.0\n", "did you mean 'h_left'"),
    ("[physics]\ng = 1.0\n", "unknown table [physics]"),
    ("[parameters]\nh_left = 'three'\n", "h_left must be a number"),
    ("[settings]\ncfl = 3.0\n", "cfl must be in"),
])
def test_bad_toml_files(tmp_path, text, fragment, capsys):
    scene = tmp_path / "scene.toml"
    scene.write_text(text)
    assert main(["run", "dam-break", "--config", str(scene)]) == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err and len(err.splitlines()) == 1


def test_toml_file_that_is_not_text_or_repeats_a_key(tmp_path, capsys):
    binary, twice = tmp_path / "binary.toml", tmp_path / "twice.toml"
    binary.write_bytes(b"\xff\xfe\x00")
    twice.write_text("h_left = 2.0\n[parameters]\nh_left = 2.5\n")
    for scene, fragment in [(binary, "is not UTF-8 text"), (twice, "'h_left' is given twice")]:
        assert main(["run", "dam-break", "--config", str(scene)]) == 2
        err = capsys.readouterr().err.strip()
        assert fragment in err and len(err.splitlines()) == 1, err


def test_toml_file_names_the_problem(tmp_path, capsys):
    scene = tmp_path / "scene.toml"
    scene.write_text('problem = "dam-break"\nnx = 50\nt_final = 0.1\n')
    assert main(["run", "--config", str(scene), "--json"]) == 0
    assert '"problem": "dam-break"' in capsys.readouterr().out
    assert main(["run", "burgers", "--config", str(scene)]) == 2
    assert "a scene of problem 'dam-break', not 'burgers'" in capsys.readouterr().err


def test_plot_rejects_unknown_figure_format(tmp_path, capsys):
    run = tmp_path / "dam.nc"
    assert main(["run", "dam-break", "--nx", "20", "--set", "frames=1", "-o", str(run),
                 "--quiet"]) == 0
    for argv in (["plot", str(run), "-o", str(tmp_path / "fig.pgn")],
                 ["plot", str(run), "--animate", str(tmp_path / "anim.mp4")]):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err.strip()
        assert "unknown format" in err and len(err.splitlines()) == 1, err


def test_good_toml_file_is_used(tmp_path, capsys):
    scene = tmp_path / "scene.toml"
    scene.write_text("[parameters]\nh_left = 2.0\n[settings]\nnx = 50\nt_final = 0.1\n")
    assert main(["run", "dam-break", "--config", str(scene), "--json"]) == 0
    assert '"cells": 50' in capsys.readouterr().out


@pytest.mark.parametrize(("values", "fragment"), [
    ({"h_left": -3.0}, "h_left must be > 0.0"),
    ({"cfl": 1.0}, "cfl must be in"),
    ({"limiter": "nope"}, "unknown limiter"),
    ({"bogus": 1}, "unknown parameter or setting 'bogus'"),
])
def test_python_api_raises_value_error_with_same_message(values, fragment):
    with pytest.raises(ValueError, match=fragment.replace("(", r"\(")) as info:
        clawlike.run("dam-break", **values)
    assert isinstance(info.value, ClawlikeInputError)


def test_grid_rejects_bad_bounds():
    with pytest.raises(ClawlikeInputError, match="must exceed lower"):
        clawlike.Grid(1.0, 0.0, 10)


@dataclass(frozen=True)
class PoisonAt(SourceTerm):
    """Writes NaN into one cell once t reaches ``time`` (to test the non-finite stop)."""

    changes = ("q",)
    has_exact = True
    time: float = 0.3
    cell: int = 37

    def step_exact(self, ctx, t, dt):
        if t + dt >= self.time:
            ctx.q[0, self.cell] = np.nan


@clawlike.register_problem("poisoned-advection")
@dataclass(frozen=True)
class PoisonedAdvection(SmoothAdvection):
    def sources(self, settings):
        return [PoisonAt()]


def test_nonfinite_run_stops_at_once_with_time_cell_and_values():
    with pytest.raises(NonFiniteStateError, match=r"t=0\.3\d* s, cell 37 .*q=nan"):
        clawlike.run("poisoned-advection", nx=100)


def test_nonfinite_run_exits_nonzero_from_cli(capsys):
    assert main(["run", "poisoned-advection", "--nx", "100", "--quiet"]) == 3
    err = capsys.readouterr().err
    assert "cell 37" in err and len(err.strip().splitlines()) == 1


def test_files_that_are_not_clawlike_output(tmp_path, capsys):
    text = tmp_path / "notes.txt"
    text.write_text("not netCDF")
    foreign = tmp_path / "foreign.nc"
    import xarray as xr

    xr.Dataset({"a": ("x", np.arange(3.0))}).to_netcdf(foreign)
    for argv, fragment in [(["info", str(text)], "is not a netCDF file"),
                           (["plot", str(text)], "is not a netCDF file"),
                           (["info", str(foreign)], "not written by clawlike"),
                           (["run", "--from", str(foreign)], "not written by clawlike"),
                           (["run", "dam-break", "-o", str(foreign)], "add --overwrite")]:
        assert main(argv) == 2, argv
        err = capsys.readouterr().err.strip()
        assert fragment in err and len(err.splitlines()) == 1, (argv, err)
