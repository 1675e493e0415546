"""Discovery walk-through: a cooling-loop bench run the nominal model cannot explain.

The "bench" is the cooling benchmark (1800 s, load steps at 600 s and 1200 s)
run through the loop with the library's wax thermostat and a fouled radiator
(UA 1200 W/K instead of 1800 W/K), measured with 0.15 K and 0.5 % sensor
noise. The starting model is the nominal ``cooling_loop`` example, which has
neither.

What to look at, in ``discover_cooling.png`` and the printed log:

1. the nominal model, calibrated, is off by more than 10 K RMS, in windows
   covering every operating region (top row red, bottom row red residuals);
2. round 1 tries every catalogue effect; the thermostat wins by a wide BIC
   margin (warm-up and flows change), is adopted and everything recalibrated;
3. round 2 names the fouled radiator, with its UA and confidence interval;
4. the residual is then white at the noise level (blue), on the held-out
   stretches (grey) as well as on the calibration samples.

``main()`` asserts both effects are found in that order and the gap closes
to the noise on every signal. It takes about half a minute to a minute.
"""

from benchtwin.discovery import discover
from benchtwin.discovery.report import prediction_table, write_json, write_plot
from benchtwin.discovery.synthetic import cooling_data
from benchtwin.examples import cooling_loop

HIDDEN = {"thermostat": True, "radiator.UA": 1200.0}


def build(**kw):
    """The starting model: the nominal cooling loop."""
    return cooling_loop.build(**kw)


def run(seed=7, verbose=True, **kw):
    """Generate the bench data with the hidden effects and run discovery on it."""
    frame = cooling_data(seed=seed, **HIDDEN)
    return discover("cooling_loop", frame, verbose=verbose, **kw)


def table(result):
    """Measured signals beside the nominal and the final model (``benchtwin simulate``'s CSV)."""
    return prediction_table(result)


def plot(result, path):
    write_plot(result, path)


def main():
    result = run()
    rep = result.report
    plot(result, "discover_cooling.png")
    write_json(rep, "discover_cooling.json")
    print(f"verdict: {rep['verdict']}; added: {rep['added']}")
    for col in rep["noise"]:
        print(f"  {col:18s} rms before {rep['rms_before'][col]:.3g}, after "
              f"{rep['rms_after'][col]:.3g}, noise {rep['noise'][col]:.3g}, held out "
              f"{rep['heldout_rms'][col]:.3g}")
    for e in rep["effects"]:
        pars = ", ".join(f"{p['path']} = {p['value']:.4g} [{p['ci95'][0]:.4g}, "
                         f"{p['ci95'][1]:.4g}] ({p['identifiability']})" for p in e["parameters"])
        print(f"  {e['id']} at {e['attachment']['where']}: {pars}; margin {e['margin']:.3g}")
    assert rep["added"] == ["thermostat", "radiator_fouling"], rep["added"]
    assert rep["verdict"] == "explained"
    assert all(rep["rms_after"][c] <= 1.5 * rep["noise"][c] for c in rep["noise"])
    print("report in discover_cooling.json, plot in discover_cooling.png")


if __name__ == "__main__":
    main()
