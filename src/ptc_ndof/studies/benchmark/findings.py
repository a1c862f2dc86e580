"""The sentences a benchmark table supports, computed from its rows (what the documentation
quotes, so every claim about the comparison is printed by the command that made the table).

One line per fact, each naming its cell (robot / plant / reference) and its numbers:

- the ranking by steady-state error, per gain set, with each law's torque variation;
- tuned ÷ default error, per controller;
- each extra plant ÷ the first one (how much the unmodelled physics costs each law);
- the held-out condition: tuned error there, its ratio to the tuned-on error, tuned ÷ default;
- the ablations: PTC-RLC against the same gains without the Actor, Slotine–Li against the
  same gains with Γ = 0, and Slotine–Li with Γ = 0 against CT-PD (both defaults: the feedback
  structure, not the adaptation);
- the control step in RNEAs, from the same run as the table.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

__all__ = ["findings"]


def _fmt(x: Any) -> str:
    if not isinstance(x, (int, float)) or not math.isfinite(x):
        return "n/a"
    return f"{x:.3g}"


def _ratio(a: Any, b: Any) -> float:
    ok = all(isinstance(v, (int, float)) and math.isfinite(v) for v in (a, b))
    return float(a) / float(b) if ok and b else math.nan


def _label(controller: str) -> str:
    from ptc_ndof.viz.palette import controller_label

    law, _, options = str(controller).partition(":")
    return controller_label(law) + (f":{options}" if options else "")


def _unique(rows: Iterable[dict[str, Any]], key: str) -> list[Any]:
    return list(dict.fromkeys(r.get(key) for r in rows))


class _Rows:
    """Look-ups into the table's rows by their axes."""

    def __init__(self, rows: list[dict[str, Any]]) -> None:
        self.rows = rows
        self.index = {
            (r["robot"], r["plant"], r["reference"], r["controller"], r["gains"], r["check"]): r
            for r in rows
        }

    def metric(self, *key: Any, metric: str = "ss_rms", check: str = "tuned-on") -> float:
        """``metric`` of the row (robot, plant, reference, controller, gains) on ``check``
        (NaN if it is missing or did not complete)."""
        row = self.index.get((*key, check))
        ok = row is not None and row.get("status") == "complete"
        return float(row[metric]) if ok and row is not None else math.nan


def findings(table: Any) -> list[str]:
    """The table's findings, one sentence a line (see the module docstring)."""
    rows = [r for r in getattr(table, "rows", table) if "check" in r]
    if not rows:
        return []
    look = _Rows(rows)
    robots, plants = _unique(rows, "robot"), _unique(rows, "plant")
    refs, ctrls = _unique(rows, "reference"), _unique(rows, "controller")
    gains = [g for g in ("default", "tuned") if g in _unique(rows, "gains")]
    lines: list[str] = []
    for robot in robots:
        for ref in refs:
            for plant in plants:
                cell = (robot, plant, ref)
                where = f"{robot} / {plant} / {ref}"
                lines += [_ranking(look, cell, ctrls, g, where) for g in gains]
                if len(gains) == 2:
                    lines.append(_tuned_over_default(look, cell, ctrls, where))
                lines += _held_out(look, cell, ctrls, gains, where)
                lines += _ablations(look, cell, ctrls, gains, where)
            lines += _plants(look, robot, ref, plants, ctrls, gains)
        lines.append(_step_cost(look, robot, plants[0], refs[0], ctrls))
    return [line for line in lines if line]


def _ranking(look: _Rows, cell: tuple, ctrls: list[str], gains: str, where: str) -> str:
    got = [
        (c, look.metric(*cell, c, gains), look.metric(*cell, c, gains, metric="torque_tv"))
        for c in ctrls
    ]
    ranked = sorted((g for g in got if math.isfinite(g[1])), key=lambda g: g[1])
    if not ranked:
        return ""
    text = ", ".join(f"{_label(c)} {_fmt(e)} (TV {_fmt(tv)})" for c, e, tv in ranked)
    failed = [_label(c) for c, e, _ in got if not math.isfinite(e)]
    line = f"{where}, {gains} gains, ss_rms [rad] (torque TV [N·m/s]), best first: {text}"
    if failed:
        line += f"; no result: {', '.join(failed)}"
    ptc = [i for i, (c, _, _) in enumerate(ranked) if str(c).split(":")[0] == "ptc-rlc"]
    if ptc:
        line += f"; PTC-RLC ranks {ptc[0] + 1} of {len(ranked)}"
    return line


def _tuned_over_default(look: _Rows, cell: tuple, ctrls: list[str], where: str) -> str:
    parts = [f"{_label(c)} {_fmt(_over(look, cell, c, 'tuned-on'))}" for c in ctrls]
    return f"{where}, tuned ÷ default ss_rms: {', '.join(parts)}"


def _over(look: _Rows, cell: tuple, ctrl: str, check: str) -> float:
    """Tuned ÷ default ss_rms of one controller on one check."""
    tuned = look.metric(*cell, ctrl, "tuned", check=check)
    return _ratio(tuned, look.metric(*cell, ctrl, "default", check=check))


def _held_out(
    look: _Rows, cell: tuple, ctrls: list[str], gains: list[str], where: str
) -> list[str]:
    lines = []
    for g in gains:
        got = [
            (c, look.metric(*cell, c, g, check="held-out"), look.metric(*cell, c, g)) for c in ctrls
        ]
        if not any(math.isfinite(h) for _, h, _ in got):
            continue
        text = ", ".join(
            f"{_label(c)} {_fmt(h)} (×{_fmt(_ratio(h, on))} the tuned-on)" for c, h, on in got
        )
        lines.append(f"{where}, held out, {g} gains, ss_rms [rad]: {text}")
    if len(gains) == 2:
        ratios = [(c, _over(look, cell, c, "held-out")) for c in ctrls]
        if any(math.isfinite(r) for _, r in ratios):
            text = ", ".join(f"{_label(c)} {_fmt(r)}" for c, r in ratios)
            lines.append(f"{where}, held out, tuned ÷ default ss_rms: {text}")
    return lines


def _ablations(
    look: _Rows, cell: tuple, ctrls: list[str], gains: list[str], where: str
) -> list[str]:
    lines = []
    for g in gains:
        for c in ctrls:
            law = str(c).split(":")[0]
            for label, what in (("actor=false", "the Actor off"), ("gamma=0", "Γ = 0")):
                off = look.metric(*cell, c, f"{g}:{label}")
                if not math.isfinite(off):
                    continue
                on = look.metric(*cell, c, g)
                lines.append(
                    f"{where}, {_label(c)} {g} gains {_fmt(on)} rad against the same gains "
                    f"with {what} {_fmt(off)} rad (×{_fmt(_ratio(off, on))})"
                )
            if law == "slotine-li" and g == "default":
                frozen = look.metric(*cell, c, "default:gamma=0")
                ctpd = [d for d in ctrls if str(d) == "ctpd"]
                if ctpd and math.isfinite(frozen):
                    plain = look.metric(*cell, ctpd[0], "default")
                    times = _fmt(_ratio(frozen, plain))
                    lines.append(
                        f"{where}, Slotine–Li with Γ = 0 (default Λ, K_D) {_fmt(frozen)} rad "
                        f"against CT-PD (default) {_fmt(plain)} rad (×{times}): the feedback "
                        "structure, no adaptation"
                    )
    return lines


def _plants(
    look: _Rows, robot: Any, ref: Any, plants: list[str], ctrls: list[str], gains: list[str]
) -> list[str]:
    lines = []
    for plant in plants[1:]:
        for g in gains:
            got = [
                (
                    c,
                    _ratio(
                        look.metric(robot, plant, ref, c, g),
                        look.metric(robot, plants[0], ref, c, g),
                    ),
                )
                for c in ctrls
            ]
            ranked = sorted((x for x in got if math.isfinite(x[1])), key=lambda x: x[1])
            if ranked:
                text = ", ".join(f"{_label(c)} {_fmt(r)}" for c, r in ranked)
                lines.append(
                    f"{robot} / {ref}, {plant} ÷ {plants[0]} ss_rms, {g} gains, least "
                    f"disturbed first: {text}"
                )
    return lines


def _step_cost(look: _Rows, robot: Any, plant: Any, ref: Any, ctrls: list[str]) -> str:
    parts = []
    for c in ctrls:
        for g, tag in (("default", ""), ("default:gamma=0", " with Γ = 0")):
            value = look.metric(robot, plant, ref, c, g, metric="step_over_rnea")
            if math.isfinite(value):
                parts.append(f"{_label(c)}{tag} {_fmt(value)}")
    row = next((r for r in look.rows if r["robot"] == robot), {})
    if not parts:
        return ""
    return (
        f"{robot}, control step in RNEAs (default gains, {plant}, this run; one pin.rnea = "
        f"{_fmt(row.get('rnea_us'))} µs): {', '.join(parts)}"
    )
