"""Figures of a sweep: curves over one parameter, contour maps over two.

Axes and titles carry symbols and units (μ, L_s [m s⁻¹], x∞ [m]; see
:mod:`clawlike.studies.labels`), legends sit below the panels, markers on the
edges of the parameter range are drawn whole, and a region without values is
hatched and named in the legend.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from clawlike.errors import ClawlikeInputError
from clawlike.studies.labels import axis_label, symbol
from clawlike.studies.sweep.dataset import MACHINE_DEPENDENT

__all__ = ["HEADLINE", "check_figure_sweep", "map_figure", "member_values", "plot_map",
           "plot_sweep", "result_names"]


HEADLINE = ("runout_m", "front_stop_time_s", "static_time_s", "back_height_m")
#: Hatching of the parts of a map where a value is undefined.
BLANK_HATCH = "////"


def _pyplot():
    from clawlike.plotting import pyplot

    return pyplot()


def _member_masks(ds, x: str, y: str, variable: str) -> dict[str, np.ndarray]:
    shape = ds["error"].transpose(y, x).shape
    moving = (~np.isfinite(ds["static_time_s"].transpose(y, x).values)
              if "static_time_s" in ds else np.zeros(shape, bool))
    failed = (ds["error"].transpose(y, x).values != "") if "error" in ds else np.zeros(shape,
                                                                                        bool)
    return {"failed": failed, "moving": moving & ~failed,
            "outflow": _reached_outflow(ds, x, y, variable) & ~failed}


def _draw_members(ax, mx, my, masks, static_known: bool = True) -> None:
    """A marker per member (unclipped, so those on the edges show whole); ``static_known``:
    the members report when they came to rest (``static_time_s``)."""
    ok = ~masks["moving"] & ~masks["failed"]
    style = {"clip_on": False, "zorder": 5}
    ax.plot(mx[ok], my[ok], "k.", ms=4,
            label="member, static by t_final" if static_known else "member", **style)
    if masks["moving"].any():
        ax.plot(mx[masks["moving"]], my[masks["moving"]], "kx", ms=6,
                label="member still moving at t_final", **style)
    if masks["outflow"].any():
        ax.plot(mx[masks["outflow"]], my[masks["outflow"]], "w^", mec="k", ms=6,
                label="front reached the channel end", **style)
    if masks["failed"].any():
        ax.plot(mx[masks["failed"]], my[masks["failed"]], "rs", ms=6, label="member failed",
                **style)


def _contour_panel(fig, ax, mx, my, values, label: str, mark: float | None, mark_label: str):
    masked = np.ma.masked_invalid(values)
    if masked.count() < 4 or mx.shape[0] < 2 or mx.shape[1] < 2:
        return
    if np.ma.getmaskarray(masked).any():  # say what a blank region is, not leave it white
        ax.fill_between([mx.min(), mx.max()], my.min(), my.max(), facecolor="none",
                        edgecolor="0.6", hatch=BLANK_HATCH, lw=0, zorder=0,
                        label="no value: member failed or still moving at t_final")
    filled = ax.contourf(mx, my, masked, levels=12, cmap="viridis")
    fig.colorbar(filled, ax=ax, label=label)
    lines = ax.contour(mx, my, masked, levels=filled.levels[::2], colors="k", linewidths=0.6)
    ax.clabel(lines, fontsize=7, fmt="%.3g")
    if mark is not None and np.nanmin(values) < mark < np.nanmax(values):
        special = ax.contour(mx, my, masked, levels=[mark], colors="r", linewidths=2.2)
        ax.clabel(special, fontsize=8, fmt=f"{mark_label} = %.3g")


def map_figure(ds, x: str = "mu", y: str = "Ls", variable: str = "runout_m",
               highlight: float | None = None):
    """The Figure of :func:`plot_map` (not saved)."""
    plt = _pyplot()
    xs, ys = ds[x].values.astype(float), ds[y].values.astype(float)
    panels = [(member_values(ds, variable, order=(y, x)), axis_label(ds, variable), highlight)]
    if "static_time_s" in ds and "front_stop_time_s" in ds:
        lag = (ds["static_time_s"] - ds["front_stop_time_s"]).transpose(y, x)
        panels.append((lag.values, f"{symbol('lag_s')} [s]", None))
    fig, axes = plt.subplots(1, len(panels), figsize=(5.8 * len(panels), 5.0), squeeze=False,
                             layout="constrained")
    mx, my = np.meshgrid(xs, ys)
    masks = _member_masks(ds, x, y, variable)
    for ax, (values, label, mark) in zip(axes[0], panels, strict=True):
        _contour_panel(fig, ax, mx, my, values, label, mark, symbol(variable))
        _draw_members(ax, mx, my, masks, static_known="static_time_s" in ds)
        ax.set_xlabel(axis_label(ds, x))
        ax.set_ylabel(axis_label(ds, y))
        ax.set_title(label, fontsize=10)
    handles, labels = [], []
    for ax in axes[0]:
        for handle, text in zip(*ax.get_legend_handles_labels(), strict=True):
            if text not in labels:
                handles.append(handle)
                labels.append(text)
    fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 3),
               fontsize=8, frameon=False)
    fixed = ds.attrs.get("sweep_fixed", "")
    fig.suptitle(f"{ds.attrs.get('problem', '')} over {symbol(x)} and {symbol(y)}: "
                 f"{fixed or 'no fixed values'}, other parameters at their defaults",
                 fontsize=9)
    return fig


def plot_map(ds, x: str = "mu", y: str = "Ls", path: str | Path | None = None,
             variable: str = "runout_m", highlight: float | None = None):
    """Map of a two-parameter sweep: contours of ``variable`` and of t∞ − t_xf.

    Left: filled contours of ``variable`` (the run-out x∞ by default) over
    (``x``, ``y``), labelled contour lines, and with ``highlight`` a thick
    line through the pairs that give that value. Right (when the summary has
    them): t∞ − t_xf = static_time_s − front_stop_time_s. Members are
    dots; an ``x`` marks one that was not static by t_final (t∞ undefined, so
    the right panel has no value there: hatched), a triangle one whose front
    reached the channel end (its run-out is then the channel length), a red
    square one that failed.

    Returns the written path, or the matplotlib Figure when ``path`` is None.
    """
    fig = map_figure(ds, x, y, variable, highlight)
    return _save(fig, path)


def _reached_outflow(ds, x: str, y: str, variable: str) -> np.ndarray:
    """Members whose front reached the channel end (run-out cut short by the outflow)."""
    shape = ds["error"].transpose(y, x).shape
    if variable != "runout_m" or "dx_m" not in ds:
        return np.zeros(shape, bool)
    length = ds["length"] if "length" in ds.coords else ds.attrs.get("param_length")
    if length is None:
        return np.zeros(shape, bool)
    reached = ds["runout_m"] >= length - 0.5 * ds["dx_m"]
    return np.asarray(reached.transpose(y, x).values, bool)


def _save(fig, path):
    from clawlike.plotting import save_figure

    return fig if path is None else save_figure(fig, path)


def member_values(ds, name: str, order: tuple[str, ...] | None = None) -> np.ndarray:
    """Variable ``name`` as floats, NaN for the members without a value (an integer
    count's ``_FillValue``, as a failed member has); its dimensions in ``order`` if given
    (an ``xarray.Dataset``'s)."""
    variable = ds[name] if order is None else ds[name].transpose(*order)
    values = np.asarray(variable.values, dtype=float)
    fill = variable.attrs.get("_FillValue")
    return np.where(values == fill, np.nan, values) if fill is not None else values


def result_names(ds, limit: int = 4) -> list[str]:
    """The results a sweep's table and figures show: the headline values of the problem
    (:data:`HEADLINE`, the collapse's run-out and times) where it reports them, else up to
    ``limit`` numeric summary values that are not machine dependent
    (:data:`~clawlike.studies.sweep.dataset.MACHINE_DEPENDENT`), those that vary over the
    members first, each group in the file's order.

    ``ds`` is a :class:`~clawlike.io.plain.PlainDataset` or an ``xarray.Dataset``.
    """
    headline = [n for n in HEADLINE if n in ds]
    if headline:
        return headline
    dims = tuple(ds["error"].dims)
    candidates = [n for n in ds.data_vars if ds[n].dims == dims
                  and ds[n].dtype.kind in "if" and n not in MACHINE_DEPENDENT]

    def varies(name: str) -> bool:
        values = member_values(ds, name)
        values = values[np.isfinite(values)]
        return values.size > 1 and values.min() < values.max()

    return sorted(candidates, key=lambda name: not varies(name))[:limit]


def curves_figure(ds):
    """Curves of the results (:func:`result_names`) against the one varied parameter."""
    dims = list(ds["error"].dims)
    names = result_names(ds)
    if not names:
        raise ClawlikeInputError("the sweep has no numeric results to draw")
    fig, axes = _pyplot().subplots(1, len(names), figsize=(3.8 * len(names), 3.6),
                                   squeeze=False, layout="constrained")
    for ax, name in zip(axes[0], names, strict=True):
        ax.plot(ds[dims[0]].values, member_values(ds, name), "o-", clip_on=False)
        ax.margins(0.06)
        ax.set_xlabel(axis_label(ds, dims[0], with_description=False))
        ax.set_ylabel(axis_label(ds, name))
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"{ds.attrs.get('problem', '')} over {symbol(dims[0])}", fontsize=9)
    return fig


def map_variable(ds) -> str:
    """What a two-parameter map shows: the first of :func:`result_names` (the run-out
    where the members report it).

    Raises ClawlikeInputError when the members report none.
    """
    names = result_names(ds, limit=1)
    if not names:
        raise ClawlikeInputError("--figure: the members report no value to map")
    return names[0]


def check_figure_sweep(vary: dict) -> None:
    """Refuse, before any member runs, a ``--figure`` that :func:`plot_sweep` cannot draw:
    a sweep over one or two numeric parameters (``vary``: name -> values, as the sweep's
    plan converts them)."""
    numeric = [name for name, values in vary.items()
               if all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)]
    if len(vary) > 2 or len(numeric) != len(vary):
        raise ClawlikeInputError("--figure draws sweeps over one or two numeric parameters")


def plot_sweep(ds, path: str | Path, highlight: float | None = None) -> Path:
    """Figure of a sweep: curves against one varied parameter, or :func:`plot_map` for two."""
    dims = list(ds["error"].dims)
    numeric = [d for d in dims if ds[d].dtype.kind in "if"]
    if len(dims) == 2 and len(numeric) == 2:
        return plot_map(ds, dims[0], dims[1], path, variable=map_variable(ds),
                        highlight=highlight)
    if len(dims) != 1 or not numeric:
        raise ClawlikeInputError("--figure draws sweeps over one or two numeric parameters")
    return _save(curves_figure(ds), path)
