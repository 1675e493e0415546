"""REPORT.json and the report figure of a discovery run.

The JSON holds, keyed by measured column where per signal: ``verdict``,
``added`` (effect ids in the order adopted), ``rms_before``/``rms_after``,
``max_before``/``max_after``, ``noise`` (with ``noise_floor``: the columns
whose noise is below what the fits resolve, and the sigma they get instead),
``heldout_rms`` and
``calibration_rms`` of the final model, ``windows`` (where the nominal
model's residual exceeds the noise), ``candidates`` (every model tried
with its BIC and its gain over the model it extended), ``effects`` (each
adopted effect with its attachment point, parameters with 95 % confidence
intervals and identifiability flags, and its margin over the runner-up),
``nominal`` (the calibrated uncertain parameters), ``unnamed`` (terms found
by regression), ``abstained`` and ``log``.
"""

import json
import math

import numpy as np


def build_report(d):
    """The report dict of a :class:`~.workflow.Discovery`."""
    nom, fin = d.nominal, d.final
    cal = d.cal_mask
    report = {
        "system": d.subject.name,
        "data": d.measurement.path,
        "verdict": d.verdict,
        "added": [e.id for e, *_ in d.adopted]
        + [f"unnamed:{u['balance']}" for u in d.unnamed if u.get("adopted")],
        "rms_before": nom.analysis.rms(),
        "rms_after": fin.analysis.rms(),
        "max_before": nom.analysis.max(),
        "max_after": fin.analysis.max(),
        "noise": {c: s.noise for c, s in nom.analysis.signals.items()},
        "noise_floor": {c: dict(f) for c, f in d.noise_floors.items()},
        "whiteness_p_before": {c: s.ljung_box_p for c, s in nom.analysis.signals.items()},
        "whiteness_p_after": {c: s.ljung_box_p for c, s in fin.analysis.signals.items()},
        "calibration_rms": _rms_on(fin, d, cal),
        "heldout_rms": fin.heldout,
        "heldout_s": _spans(d.measurement.t, ~cal),
        "windows": [dict(w) for w in nom.analysis.windows],
        "windows_after": [dict(w) for w in fin.analysis.windows],
        "nominal": [e.as_dict() for e in nom.fit.estimates],
        "final_uncertain": [e.as_dict() for e in fin.fit.estimates if e.owner == "nominal"],
        "effects": [],
        "candidates": [],
        "unnamed": [],
        "abstained": list(d.abstained),
        "mapping": {"inputs": {ch.column: ch.path for ch in d.subject.inputs},
                    "outputs": {ch.column: (ch.path if ch.gain == 1 else f"{ch.path}*{ch.gain:g}")
                                for ch in d.subject.outputs},
                    "unused": list(getattr(d.subject, "unused", []))},
        "samples": {"total": int(len(cal)), "calibration": int(cal.sum()),
                    "heldout": int((~cal).sum())},
        "seconds": d.seconds,
        "log": list(d.log),
    }
    values = fin.fit.values()
    for effect, where, trial, margin, runner in d.adopted:
        # parameters as the final model has them (recalibrated with every later effect)
        report["effects"].append({
            "id": effect.id, "title": effect.title, "physics": effect.physics,
            "attachment": where.as_dict(),
            "parameters": [e.as_dict() for e in fin.fit.estimates if e.owner == effect.id],
            "parameters_when_adopted": [e.as_dict() for e in trial.fit.estimates
                                        if e.owner == effect.id],
            "derived": effect.readout(values, d.subject),
            "round": trial.round, "delta_bic": trial.delta_bic, "margin": margin,
            "runner_up": runner})
    for tr in d.candidates:
        report["candidates"].append({
            "round": tr.round, "effect": tr.label,
            "score": None if not math.isfinite(tr.bic) else tr.bic, "score_kind": "BIC",
            "delta_bic": None if not math.isfinite(tr.bic) else tr.delta_bic,
            "rms": tr.analysis.rms() if tr.analysis else None,
            "heldout_rms": tr.heldout or None,
            "parameters": [e.as_dict() for e in tr.fit.estimates] if tr.fit else [],
            "jacobian": getattr(tr, "jacobian", None), "note": tr.note})
    for u in d.unnamed:
        report["unnamed"].append({k: v for k, v in u.items() if k != "trial"})
    return _clean(report)


def _rms_on(trial, d, mask):
    y = trial.fit.prediction.y
    return {c: float(np.sqrt(np.mean((y[c] - v)[mask] ** 2)))
            for c, v in d.measurement.outputs.items()}


def _spans(t, mask):
    out, a = [], None
    for i, m in enumerate(mask):
        if m and a is None:
            a = i
        if (not m or i == len(mask) - 1) and a is not None:
            b = i if m else i - 1
            out.append([float(t[a]), float(t[b])])
            a = None
    return out


def _clean(obj):
    """JSON-safe: numpy scalars to floats, inf/nan to None."""
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def write_json(report, path):
    with open(path, "w") as fh:
        json.dump(report, fh, indent=2)


def prediction_table(d):
    """The measured signals of discovery ``d`` beside the calibrated nominal model and the
    final one (effects added), one row per sample: a pandas DataFrame with ``time_s``
    (s), then per measured column ``C`` (in its unit) ``C``, ``nominal.C`` and
    ``final.C``."""
    import pandas as pd
    m = d.measurement
    before, after = d.nominal.fit.prediction.y, d.final.fit.prediction.y
    columns = {"time_s": m.t}
    for c in m.outputs:
        columns.update({c: m.outputs[c], f"nominal.{c}": before[c], f"final.{c}": after[c]})
    return pd.DataFrame(columns)


def write_plot(d, path):
    """Measured against model before and after; residuals with the windows shaded."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    m = d.measurement
    cols = list(m.outputs)
    fig, axes = plt.subplots(2, len(cols), figsize=(4.2 * len(cols), 6.5), squeeze=False,
                             sharex=True)
    before, after = d.nominal.fit.prediction.y, d.final.fit.prediction.y
    for j, c in enumerate(cols):
        ax, ax_r = axes[0, j], axes[1, j]
        ax.plot(m.t, m.outputs[c], ".", ms=1.5, color="0.5", label="measured")
        ax.plot(m.t, before[c], "-", lw=1.2, color="tab:red", label="nominal, calibrated")
        ax.plot(m.t, after[c], "-", lw=1.2, color="tab:blue",
                label="with " + (", ".join(e.id for e, *_ in d.adopted) or "nothing added"))
        ax.set_title(c, fontsize=9)
        ax.grid(True, alpha=0.3)
        ax_r.plot(m.t, m.outputs[c] - before[c], lw=0.6, color="tab:red", label="before")
        ax_r.plot(m.t, m.outputs[c] - after[c], lw=0.6, color="tab:blue", label="after")
        noise = d.nominal.analysis.signals[c].noise
        for s in (-1, 1):
            ax_r.axhline(s * noise, color="k", lw=0.6, ls=":")
        for w in d.nominal.analysis.windows:
            if w["signal"] == c:
                ax_r.axvspan(w["start_s"], w["end_s"], color="orange", alpha=0.2, lw=0)
        for a, b in _spans(m.t, ~d.cal_mask):
            ax.axvspan(a, b, color="0.85", alpha=0.5, lw=0)
        ax_r.set_xlabel("time [s]")
        ax_r.grid(True, alpha=0.3)
        if j == 0:
            ax.legend(fontsize=7)
            ax_r.legend(fontsize=7)
            ax_r.set_ylabel("measured - model")
    fig.suptitle(f"{d.subject.name}: {d.verdict}\ngrey: held out of the fit; orange: "
                 "windows over the noise", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
