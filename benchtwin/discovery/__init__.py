"""Discrepancy discovery: where model and measurement disagree, and what is missing.

``discover(system, data)`` calibrates the nominal model on measured data,
analyses the residuals, tries the catalogue's named effects (thermostat,
radiator fouling, pump wear, hose heat loss, Coulomb and Stribeck friction,
...), adopts the one that clearly wins, and repeats until the residual is
white at the noise level; where nothing in the catalogue helps it fits an
unnamed term by sparse regression. ``discover_cli`` is what
``benchtwin discover SYSTEM DATA.csv --json REPORT.json --plot REPORT.png``
runs.

Modules, one job each: :mod:`.data` (reading bench CSVs), :mod:`.subject`
(columns onto the model), :mod:`.model` (predictions with exact
sensitivities), :mod:`.calibrate` (Levenberg-Marquardt, confidence
intervals, identifiability), :mod:`.residuals` (noise, whiteness, windows),
:mod:`.catalogue` and :mod:`.effects` (the named hypotheses),
:mod:`.regression` (the unnamed term), :mod:`.workflow` (the iteration),
:mod:`.report` (REPORT.json and plots).
"""

import os
import warnings

from .catalogue import all_effects, catalogue
from .data import Measurement, read_measurement

__all__ = ["discover", "discover_cli", "read_measurement", "Measurement", "catalogue",
           "all_effects"]


def discover(system, data, mapping=None, holdout=0.2, profile=None, verbose=False, **kw):
    """Run the discrepancy workflow.

    Parameters
    ----------
    system : str or module
        A bundled example name (``"cooling_loop"``, ``"electric_pump"``,
        ``"engine_coastdown"`` have discovery profiles; ``"fan_cooling"``, a model
        with events, is fitted through the simulator), the path of a Python file
        following the example convention, or an example module.
    data : str or pandas.DataFrame
        Measured data: a ``time_s`` column, the system's input columns and
        measured columns (matched to model variables; see :mod:`.subject`).
        Other columns are left out, with a warning naming them.
    mapping : dict column -> variable, optional
        Explicit column mapping (``"flow_m3_s": "pump.V_flow"``, or
        ``"variable*gain"``).
    holdout : float
        Fraction of the record kept out of every fit, to check the adopted
        model on data it has not seen.
    profile : dict, optional
        Overrides the system's discovery profile (``uncertain``, ``effects``).
    verbose : bool
        Print the progress.
    **kw
        Passed to :class:`~.workflow.Workflow` (``min_gain``, ``margin``,
        ``max_effects``, ``rtol``, ``regression``).

    Returns
    -------
    Discovery
        With ``.report`` the REPORT.json content as a dict (``verdict``,
        ``added``, ``rms_before``, ``rms_after``, ``noise``, ``noise_floor``,
        ``windows``, ``candidates``, ``effects``...). A column without measurable
        noise is weighted by its resolution or the fits' accuracy, named in
        ``noise_floor``.
    """
    from ..io.examples import example_name, load_example
    from .data import header
    from .report import build_report
    from .subject import known_columns, make_subject
    from .systems import profile_for
    from .workflow import Workflow
    if isinstance(system, str):
        module, name = load_example(system), example_name(system)
    else:
        module, name = system, getattr(system, "__name__", "system").rsplit(".", 1)[-1]
    path = os.fspath(data) if isinstance(data, (str, os.PathLike)) else None
    columns = header(data)
    prof = profile if profile is not None else profile_for(name, module)
    # the columns the probe simulation of make_subject reads are checked first, in the
    # whole file: a bad cell is reported by read_measurement (file, line, column)
    known = known_columns(module, name, columns, mapping, prof, path)
    checked = read_measurement(data, known.input_columns, known.output_columns,
                               known.time_column)
    sample = {known.time_column: checked.t[:200],
              **{c: v[:200] for c, v in checked.inputs.items()}}
    subject = make_subject(module, name, columns, mapping, prof, sample, path, known=known)
    if subject.unused:
        these = "columns" if len(subject.unused) > 1 else "column"
        warnings.warn(f"{path or 'the data'}: {these} {', '.join(subject.unused)} "
                      f"{'match' if len(subject.unused) > 1 else 'matches'} no input or "
                      f"variable of {name}, not used (map one with "
                      f"--map COLUMN=component.variable)", stacklevel=2)
    meas = read_measurement(data, subject.input_columns, subject.output_columns,
                            subject.time_column)
    result = Workflow(subject, meas, holdout=holdout, verbose=verbose, **kw).run()
    result.report = build_report(result)
    return result


def discover_cli(system, data_path, json_path, plot_path, mapping=None, csv_path=None):
    """``benchtwin discover``: run :func:`discover`, write REPORT.json, the plot and the
    table of measured against modelled signals.

    Parameters
    ----------
    system : str
        Bundled example name or Python file.
    data_path : str
        Measured CSV.
    json_path, plot_path : str
        Where to write the report and the figure (``plot_path`` None: no plot).
    mapping : dict column -> variable, optional
    csv_path : str, optional
        Where to write :func:`~.report.prediction_table` (measured, nominal and final
        model per measured column, one row per sample); None: not written.

    Returns
    -------
    dict
        The report.
    """
    from .report import prediction_table, write_json, write_plot
    result = discover(system, data_path, mapping=mapping or None)
    write_json(result.report, json_path)
    if plot_path:
        write_plot(result, plot_path)
    if csv_path:
        prediction_table(result).to_csv(csv_path, index=False)
    return result.report
