"""Study plots: sweep responses, Monte-Carlo scatter, sensitivity ranking."""

import numpy as np


def sweep(results, parameter, metric, ax=None):
    """Metric against one swept parameter."""
    ax = ax or _axes()
    df = results[results["status"] == "ok"].sort_values(parameter)
    ax.plot(df[parameter], df[metric], "o-")
    ax.set_xlabel(parameter)
    ax.set_ylabel(metric)
    ax.grid(True, alpha=0.3)
    return ax


def scatter(results, parameters, metric, path=None):
    """One scatter panel per parameter of a Monte-Carlo study."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(parameters), figsize=(4 * len(parameters), 3.5), squeeze=False)
    df = results[results["status"] == "ok"]
    for ax, p in zip(axes[0], parameters):
        ax.scatter(df[p], df[metric], s=8)
        ax.set_xlabel(p)
        ax.set_ylabel(metric)
    fig.tight_layout()
    if path:
        fig.savefig(path, dpi=110)
    return fig


def sensitivity_ranking(results, parameters, metric):
    """Standardized regression coefficients of ``metric`` on ``parameters``, largest first.

    SRC_i = b_i std(x_i) / std(y) from a linear fit; valid where the response
    is near linear over the sampled spread (R^2 is returned to judge that).
    """
    df = results[results["status"] == "ok"]
    X = df[parameters].to_numpy(float)
    y = df[metric].to_numpy(float)
    Xs = (X - X.mean(0)) / X.std(0)
    ys = (y - y.mean()) / y.std()
    A = np.column_stack([Xs, np.ones(len(ys))])
    coef, *_ = np.linalg.lstsq(A, ys, rcond=None)
    r2 = 1 - np.sum((A @ coef - ys) ** 2) / np.sum(ys ** 2)
    ranking = sorted(zip(parameters, coef[:-1]), key=lambda kv: -abs(kv[1]))
    return ranking, float(r2)


def _axes():
    import matplotlib.pyplot as plt
    return plt.subplots(figsize=(6, 4))[1]
