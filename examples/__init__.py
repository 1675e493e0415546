"""Bundled examples, runnable as ``benchtwin simulate NAME`` or ``python examples/NAME.py``.

Each example module follows one convention:

``build(**kw) -> Component``
    the system, with its nominal parameters;
``run(**kw) -> Result``
    the study the example is about (horizon, inputs, tolerances);
``table(res) -> pandas.DataFrame`` (optional)
    the columns the example publishes (``--csv``), with ``time_s`` first;
``plot(res, path)``
    writes the example's figure;
``main()``
    runs, plots and asserts what the example shows.
"""
