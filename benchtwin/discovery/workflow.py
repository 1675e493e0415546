"""The discrepancy workflow: calibrate, look at the residual, name what is missing.

1. Calibrate the nominal model's uncertain parameters on the calibration
   samples (every sample outside the held-out stretches).
2. Analyse the residual: noise level per signal from the data, whiteness,
   windows where it exceeds the noise. If every signal is white at the
   noise level, stop: ``no_discrepancy``.
3. Try every plausible catalogue effect (one that changes a signal that is
   off): add it, recalibrate everything, score by BIC (chi-square plus
   ``k ln n``, so extra parameters must pay for themselves).
4. Adopt the best if it beats the current model by ``min_gain`` and the
   runner-up by ``margin`` (BIC units); abstain if two explain the data
   about equally well. Repeat from 2 with the adopted effect in the model.
5. When no catalogued effect helps, fit the residual of the affected balance
   by sparse regression (:mod:`.regression`) and report it as an unnamed term.

The held-out stretches never enter a fit; the report gives the adopted
model's RMS on them beside the RMS on the calibration samples.
"""

import time as _clock
from dataclasses import dataclass, field

import numpy as np

from ..errors import SimulationError
from .calibrate import calibrate
from .catalogue import catalogue
from .effects.base import column_kind
from .model import Trajectory
from .residuals import analyse, noise_floor, noise_model

#: BIC decrease an effect must bring over the current model to be adopted
MIN_GAIN = 10.0
#: BIC lead the best effect must have over the runner-up to be named
MARGIN = 10.0


@dataclass
class Variant:
    """One model: the subject with some effects added, compiled, with its free quantities."""

    effects: tuple
    csys: object
    free: list
    system: object = None
    injected: object = None   # an unnamed term (regression), if any


@dataclass
class Trial:
    """One calibrated variant and what it scores."""

    label: str
    variant: Variant
    fit: object
    analysis: object
    heldout: dict
    bic: float
    round: int = 0
    delta_bic: float = 0.0
    seconds: float = 0.0
    note: str = ""


@dataclass
class Discovery:
    """Everything the workflow found (turned into REPORT.json by :mod:`.report`)."""

    subject: object
    measurement: object
    sigma: dict
    cal_mask: np.ndarray
    nominal: Trial
    final: Trial
    adopted: list = field(default_factory=list)      # (effect, attachment, trial, margin, runner_up)
    candidates: list = field(default_factory=list)   # Trial, every one tried
    unnamed: list = field(default_factory=list)      # regression results
    abstained: list = field(default_factory=list)
    #: column -> {"sigma", "reason"} of the columns whose noise is below what the
    #: fits can resolve, weighted by that floor instead (see ``residuals.noise_floor``)
    noise_floors: dict = field(default_factory=dict)
    verdict: str = "no_discrepancy"
    seconds: float = 0.0
    log: list = field(default_factory=list)


#: a model with events is first fitted on a part of the record: one holding its first
#: two events, then PREFIX_GROWTH times as much, and so on, each fit starting from the
#: one before; where it has fewer events, this fraction of the record (see
#: ``Workflow._prefix_start``). Parts shorter than PREFIX_MIN_SAMPLES samples are left out
PREFIX_FRACTION = 1.0 / 3.0
PREFIX_GROWTH = 2.0
PREFIX_MIN_SAMPLES = 60


class Workflow:
    """Runs the iteration on one subject and one measurement.

    Parameters
    ----------
    subject : Subject
    measurement : Measurement
    holdout : float
        Fraction of the record held out of every fit (in stretches spread
        over the record); 0 uses every sample.
    rtol : float
        Integrator tolerance of the fits.
    max_effects : int
    min_gain, margin : float
        BIC thresholds of adoption (see module notes).
    regression : bool
        Try an unnamed term when the catalogue has nothing.
    workers : int, optional
        Candidates calibrated in parallel (forked processes; default: the
        CPUs available, at most 4; 1 runs them here).
    """

    def __init__(self, subject, measurement, holdout=0.2, rtol=1e-7, max_effects=3,
                 min_gain=MIN_GAIN, margin=MARGIN, regression=True, verbose=False, workers=None):
        self.subject = subject
        self.meas = measurement
        self.rtol = rtol
        self.max_effects = max_effects
        self.min_gain, self.margin = min_gain, margin
        self.regression = regression
        self.verbose = verbose
        self.sigma, self.noise_floors = {}, {}
        for c, v in measurement.outputs.items():
            floor, reason = noise_floor(v, rtol)
            self.sigma[c] = noise_model(v, floor=floor)
            if np.all(self.sigma[c] <= floor * (1.0 + 1e-9)):
                self.noise_floors[c] = {"sigma": floor, "reason": reason}
        self.cal_mask = holdout_mask(measurement.t, holdout)
        self.log = []
        self.fd_effects = set()
        self.workers = default_workers() if workers is None else int(workers)

    def say(self, text):
        self.log.append(text)
        if self.verbose:
            print(text)

    # -- models ------------------------------------------------------------
    def variant(self, effects, injected=None):
        from .. import build
        options = {}
        for e in effects:
            options.update(e.options(self.subject))
        system = self.subject.build(options)
        for e in effects:
            e.graft(system, self.subject)
        csys = build(system)
        if injected is not None:
            csys = injected.compile(csys)
        info = csys.info
        free = [f for f in self.subject.uncertain
                if (f.path in info.p_paths if f.kind == "parameter" else
                    f.path in info.x_paths if f.kind == "initial" else True)]
        for e in effects:
            free += e.free(self.subject, info)
        if injected is not None:
            free += injected.free()
        return Variant(tuple(effects), csys, free, system, injected)

    def trial(self, label, variant, warm=None, round_=0):
        """Calibrate ``variant`` (starting from ``warm`` values where paths agree) and score it."""
        wall = _clock.perf_counter()
        free = [f.with_value(warm[f.path]) if warm and f.path in warm else f
                for f in variant.free]
        variant.free = free
        U = self.subject.input_matrix(self.meas, variant.csys)
        traj = Trajectory(variant.csys, self.meas.t, U, self.subject.outputs, free,
                          rtol=self.rtol, atol=self.rtol * 1e-2)
        # effects whose sensitivities failed once go straight to finite differences
        if any(e.id in self.fd_effects for e in variant.effects):
            traj.jacobian_method = "finite differences (sensitivities failed)"
        start = self._prefix_start(traj, variant, U, free)
        try:
            fit = calibrate(traj, self.meas.outputs, self.sigma, self.cal_mask, theta0=start)
        except SimulationError:
            if start is None:
                raise
            # the parts' fit led where the whole record does not simulate (a thermostat
            # driven to its bound on the fan loop): from the model's values instead
            fit = calibrate(traj, self.meas.outputs, self.sigma, self.cal_mask)
        pred = fit.prediction
        ana = analyse(self.meas.t, self.meas.outputs, pred.y, self.sigma, self.meas.inputs,
                      floored=self.noise_floors)
        held = ~self.cal_mask
        heldout = {c: float(np.sqrt(np.mean((pred.y[c] - v)[held] ** 2))) if held.any() else None
                   for c, v in self.meas.outputs.items()}
        tr = Trial(label, variant, fit, ana, heldout, fit.bic, round_,
                   seconds=_clock.perf_counter() - wall)
        tr.jacobian = traj.jacobian_method
        if traj.jacobian_method != "sensitivities" and variant.effects:
            self.fd_effects.add(variant.effects[-1].id)
        tr.traj = traj
        self.say(f"  {label:32s} BIC {fit.bic:12.1f}  chi2/n {fit.chi2 / fit.n:8.3f}  "
                 f"k {fit.k}  it {fit.iterations:2d}  {tr.seconds:5.1f} s")
        return tr

    def _prefix_start(self, traj, variant, U, free):
        """Start values for a model with events, from fits on growing parts of the record
        (the first two events, then :data:`PREFIX_GROWTH` times as much, up to the
        whole), or where the model meets fewer events than two, on its first
        :data:`PREFIX_FRACTION`; None for a model without events (the model's values).

        A limit cycle's phase drifts with its parameters, and the drift adds up cycle by
        cycle: over a long record the misfit has a local minimum for every cycle gained
        or lost. A fit on a part of the record sees few cycles, so it lands in the right
        valley, and each longer part's fit starts from the shorter one's, within the
        valley that twice as many cycles leave (continuation in record length). A fouled
        radiator behind a cycling fan, 400 s with the block's two uncertain parameters:
        fitted on the first third (warm-up only) and then the whole, the conductance ended
        at 772 W/K for 1200 (chi2/n 208); on the first 208 s (two switches) and then the
        whole, at 1202."""
        if not traj.has_events or not free:
            return None
        n, t = len(self.meas.t), self.meas.t
        try:
            times = traj.event_times(traj.theta0())
        except Exception:  # noqa: BLE001 -- one part, the first third
            times = []
        if len(times) >= 2:
            # a cycle: the first part holds two events of the model as it starts (a fan's
            # first on and off) and a tenth more. A part with none leaves the parameters
            # that only the cycles measure anywhere along their valley (a fouled
            # radiator's conductance went from its start of 1620 to 752 W/K on a warm-up
            # alone, and no cycle after brought it back to 1200)
            m = int(np.searchsorted(t, times[1] + 0.1 * (times[1] - t[0]), side="right"))
            stages = []
            while m < n:
                if m >= PREFIX_MIN_SAMPLES:
                    stages.append(int(m))
                m *= PREFIX_GROWTH
        else:
            # no cycle (a run-down that ends when the shaft stops): no phase to drift,
            # and a part between the third and the whole led the Stribeck fit of the
            # coast-down to chi2/n 7.1 instead of 0.83, its parameters free along the
            # valley the high speeds leave
            m = int(n * PREFIX_FRACTION)
            stages = [m] if m >= PREFIX_MIN_SAMPLES else []
        theta = None
        for m in stages:
            short = Trajectory(variant.csys, self.meas.t[:m], U[:, :m], self.subject.outputs,
                               free, rtol=self.rtol, atol=self.rtol * 1e-2)
            cut = {c: v[:m] for c, v in self.meas.outputs.items()}
            sigma = {c: np.broadcast_to(np.asarray(v, float), (n,))[:m]
                     for c, v in self.sigma.items()}
            try:
                theta = calibrate(short, cut, sigma, self.cal_mask[:m], theta0=theta).theta
            except Exception:  # noqa: BLE001 -- the longer fits start from the last one made
                break
        return theta

    def _candidate(self, effects, warm, round_):
        e = effects[-1]
        return self.trial(e.id, self.variant(effects), warm, round_)

    def _run_pool(self, pool, adopted, warm, round_):
        """Calibrate every candidate of ``pool``; a list of Trials or Exceptions, in order."""
        jobs = [tuple(adopted) + (e,) for e, _ in pool]
        if self.workers > 1 and len(jobs) > 1:
            try:
                return _parallel(self, jobs, warm, round_)
            except OSError:  # no fork here: calibrate one after the other
                pass
        out = []
        for effects in jobs:
            try:
                out.append(self._candidate(effects, warm, round_))
            except Exception as exc:  # noqa: BLE001 -- a failing candidate is reported, not fatal
                out.append(exc)
        return out

    # -- the iteration -------------------------------------------------------
    def run(self):
        wall = _clock.perf_counter()
        subject = self.subject
        if getattr(subject, "unused", None):
            self.say(f"columns not used (matched to nothing): {', '.join(subject.unused)}")
        for c, f in self.noise_floors.items():
            self.say(f"column {c} shows no noise above its {f['reason']}: weighted with "
                     f"sigma {f['sigma']:.3g} (a noise-free column is matched no closer "
                     f"than the fits can compute it)")
        self.say(f"calibrating the nominal model of {subject.name}")
        nominal = self.trial("nominal", self.variant(()))
        if nominal.traj.has_events:
            self.say(f"  the model declares {len(nominal.variant.csys.info.events)} events: "
                     f"every fit simulates them, with Jacobians by finite differences")
        out = Discovery(subject, self.meas, self.sigma, self.cal_mask, nominal, nominal,
                        log=self.log, noise_floors=dict(self.noise_floors))
        current = nominal
        options = catalogue(subject)
        adopted = []
        round_ = 0
        while not current.analysis.adequate and len(adopted) < self.max_effects:
            round_ += 1
            off = current.analysis.discrepant()
            kinds = {column_kind(c) for c in off}
            pool = [(e, a) for e, a in options if e.id not in {x.id for x in adopted}
                    and (not e.signals or kinds & set(e.signals) or "other" in kinds)]
            if not pool:
                break
            self.say(f"round {round_}: off {', '.join(off)}; trying "
                     f"{', '.join(e.id for e, _ in pool)}")
            # adopted effects start from their fitted values, the uncertain parameters
            # from the model's own: a wrong model's calibration bends them
            warm = {e.path: e.value for e in current.fit.estimates if e.owner != "nominal"}
            trials = []
            for (e, where), got in zip(pool, self._run_pool(pool, adopted, warm, round_)):
                if getattr(got, "jacobian", "sensitivities") != "sensitivities":
                    self.fd_effects.add(e.id)
                if isinstance(got, Exception):
                    self.say(f"  {e.id}: failed ({str(got).splitlines()[0]})")
                    out.candidates.append(_failed(e.id, round_, got))
                    continue
                tr = got
                tr.delta_bic = current.bic - tr.bic
                tr.effect, tr.attachment = e, where
                trials.append(tr)
                out.candidates.append(tr)
            if not trials:
                break
            trials.sort(key=lambda t: t.bic)
            best = trials[0]
            runner = trials[1] if len(trials) > 1 else None
            lead = (runner.bic - best.bic) if runner else best.delta_bic
            if best.delta_bic < self.min_gain:
                self.say(f"  nothing improves the model (best {best.label}: "
                         f"dBIC {best.delta_bic:.1f})")
                break
            if lead < self.margin:
                self.say(f"  abstaining: {best.label} and {runner.label} explain the data "
                         f"equally well (margin {lead:.1f})")
                out.abstained.append({"round": round_, "between": [best.label, runner.label],
                                      "margin": lead})
                break
            self.say(f"  adopting {best.label} (dBIC {best.delta_bic:.1f}, margin {lead:.1f})")
            if best.variant is None:  # calibrated in a worker process: rebuild it here
                best.variant = self.variant(tuple(adopted) + (best.effect,))
            adopted.append(best.effect)
            out.adopted.append((best.effect, best.attachment, best, lead,
                                runner.label if runner else None))
            current = best
        if not current.analysis.adequate and self.regression:
            from .regression import unnamed_term
            res = unnamed_term(self, current)
            if res is not None:
                out.unnamed.append(res)
                if res.get("adopted"):
                    current = res["trial"]
        out.final = current
        if nominal.analysis.adequate:
            out.verdict = "no_discrepancy"
        elif current.analysis.adequate:
            out.verdict = "explained"
        else:
            out.verdict = "partly_explained"
        out.seconds = _clock.perf_counter() - wall
        self.say(f"verdict: {out.verdict} ({out.seconds:.1f} s)")
        return out


def holdout_mask(t, fraction, chunks=12):
    """Calibration samples: all but ``round(fraction * chunks)`` stretches of time.

    The record is cut into ``chunks`` equal stretches; the held-out ones are
    spread evenly, away from the ends (the default 0.2 of 12 holds out
    stretches 4 and 7: on the cooling benchmark 600-750 s after the first
    load step and 1050-1200 s at the end of the second load), so the
    held-out samples see transients and steady running the fit never saw.
    """
    t = np.asarray(t, dtype=float)
    mask = np.ones(len(t), dtype=bool)
    n_out = int(round(fraction * chunks))
    if n_out <= 0:
        return mask
    edges = np.linspace(t[0], t[-1], chunks + 1)
    picks = np.unique(np.round(np.linspace(0, chunks - 1, n_out + 2)[1:-1]).astype(int))
    for k in picks:
        mask &= ~((t >= edges[k]) & (t < edges[k + 1]))
    mask[0] = True
    return mask


def _failed(label, round_, exc):
    tr = Trial(label, None, None, None, {}, float("inf"), round_)
    tr.note = f"failed: {str(exc).splitlines()[0]}"
    return tr


def default_workers():
    import os
    try:
        n = len(os.sched_getaffinity(0))
    except AttributeError:
        n = os.cpu_count() or 1
    return max(1, min(n, 4))


_JOB = {}


def _work(index):
    wf, jobs, warm, round_ = _JOB["args"]
    try:
        tr = wf._candidate(jobs[index], warm, round_)
    except Exception as exc:  # noqa: BLE001 -- sent back and reported by the parent
        return index, RuntimeError(str(exc)), []
    tr.variant, tr.traj = None, None  # CasADi symbols do not travel; the parent rebuilds
    return index, tr, wf.log[-1:]


def _parallel(wf, jobs, warm, round_):
    """Candidates calibrated in forked worker processes (they inherit the compiled models)."""
    import multiprocessing as mp
    ctx = mp.get_context("fork")
    _JOB["args"] = (wf, jobs, warm, round_)
    verbose, wf.verbose = wf.verbose, False
    out = [None] * len(jobs)
    try:
        with ctx.Pool(min(wf.workers, len(jobs))) as pool:
            for index, got, lines in pool.imap_unordered(_work, range(len(jobs))):
                out[index] = got
                for line in lines:
                    wf.log.append(line)
                    if verbose:
                        print(line)
    finally:
        wf.verbose = verbose
        _JOB.clear()
    return out
