"""Find and load an example module: a bundled name or a path to a ``.py`` file.

An example follows the convention of ``examples/__init__.py``: ``build()``
returns the system, ``run(**kw)`` the study's :class:`~benchtwin.solver.Result`,
``table(res)`` (optional) the published columns, ``plot(res, path)`` the figure.
"""

import difflib
import importlib
import importlib.util
import os
import pkgutil
import sys

from ..errors import BenchtwinError, DataFileError, InputError

#: what every example must define
REQUIRED = ("build", "run")


def bundled_examples():
    """Names of the examples shipped as ``benchtwin.examples.NAME``, sorted.

    Examples
    --------
    >>> "thermal_rc" in bundled_examples()
    True
    """
    import benchtwin.examples as pkg
    return sorted(m.name for m in pkgutil.iter_modules(pkg.__path__)
                  if not m.name.startswith("_"))


def example_summaries():
    """``[(name, first line of its docstring)]`` of the bundled examples, sorted, read
    from their source without importing them.

    Examples
    --------
    >>> dict(example_summaries())["thermal_rc"][:19]
    'Thermal RC decay: a'
    """
    import ast
    import benchtwin.examples as pkg
    out = []
    for name in bundled_examples():
        path = os.path.join(pkg.__path__[0], f"{name}.py")
        try:
            with open(path, encoding="utf-8") as f:
                doc = ast.get_docstring(ast.parse(f.read())) or ""
        except (OSError, SyntaxError):
            doc = ""
        out.append((name, doc.strip().splitlines()[0] if doc.strip() else ""))
    return out


def example_name(spec):
    """Short name of an example spec: the module name or the file's stem.

    Examples
    --------
    >>> example_name("thermal_rc"), example_name("models/my_loop.py")
    ('thermal_rc', 'my_loop')
    """
    if _is_path(spec):
        return os.path.splitext(os.path.basename(spec))[0]
    return spec


def load_example(spec):
    """Import an example module.

    Parameters
    ----------
    spec : str
        A bundled example name (``"thermal_rc"`` loads
        ``benchtwin.examples.thermal_rc``) or a path to a ``.py`` file that
        follows the example convention.

    Returns
    -------
    module

    Raises
    ------
    InputError
        No bundled example of that name (the message lists them), or the
        module lacks ``build``/``run``.
    DataFileError
        The file does not exist, is a directory, or cannot be imported or
        raises when imported (names file and line).
    """
    if _is_path(spec):
        module = _load_file(spec)
    else:
        module = _load_bundled(spec)
    missing = [f for f in REQUIRED if not callable(getattr(module, f, None))]
    if missing:
        raise InputError(
            f"example {spec!r} does not define {' and '.join(f + '()' for f in missing)}",
            hint="an example module defines build() -> Component and run(**kw) -> Result "
                 "(see benchtwin/examples/__init__.py)")
    return module


def _is_path(spec):
    return spec.endswith(".py") or os.sep in spec or (os.altsep or os.sep) in spec


def _load_bundled(name):
    if not name.isidentifier():
        raise _unknown(name)
    modname = f"benchtwin.examples.{name}"
    try:
        return importlib.import_module(modname)
    except ModuleNotFoundError as exc:
        # only a missing example is "unknown"; a missing dependency inside it is not
        if exc.name == modname:
            raise _unknown(name) from None
        raise


def _unknown(name):
    names = bundled_examples()
    close = difflib.get_close_matches(name, names, n=3)
    hint = (f"did you mean {' or '.join(close)}? " if close else "") + \
        "give a bundled name or the path of a .py file that follows the example convention"
    if os.path.isdir(name):  # `benchtwin check models`: a directory, not a name
        hint = f"{name} is a directory: give the path of an example .py file in it"
    return InputError(f"no example named {name!r}; bundled examples: {', '.join(names)}",
                      hint=hint)


def _load_file(path):
    if os.path.isdir(path):
        raise DataFileError("is a directory, not an example file", path=path,
                            hint="give the path of the example's .py file")
    if not os.path.isfile(path):
        stem = example_name(path)
        hint = (f"the bundled example is given by name: {stem}" if stem in bundled_examples()
                else "check the path; bundled examples are given by name: "
                + ", ".join(bundled_examples()))
        raise DataFileError("no such example file", path=path, hint=hint)
    stem = example_name(path)
    modname = f"benchtwin_user_example_{stem}"
    spec = importlib.util.spec_from_file_location(modname, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[modname] = module  # dataclasses and pickling look the module up
    try:
        spec.loader.exec_module(module)
    except BenchtwinError:
        del sys.modules[modname]
        raise  # a model error at import already names its culprit
    except SyntaxError as exc:
        del sys.modules[modname]
        raise DataFileError(f"syntax error: {exc.msg}", path=path, line=exc.lineno,
                            hint="fix the example file") from None
    except ImportError as exc:
        del sys.modules[modname]
        raise DataFileError(f"cannot import the example: {exc}", path=path,
                            line=line_in_file(exc, path),
                            hint="install what it imports, or fix the import") from None
    except Exception as exc:  # KeyboardInterrupt and SystemExit are not caught
        del sys.modules[modname]
        # `from exc`: --traceback still shows where inside the file it failed
        raise DataFileError(f"importing the example raised {type(exc).__name__}: {exc}",
                            path=path, line=line_in_file(exc, path),
                            hint="fix the example file at that line") from exc
    return module


def line_in_file(exc, path):
    """Line of the deepest frame of ``exc``'s traceback that runs in file ``path``, or None.

    The deepest such frame is the example's own line nearest the failure: the
    raise itself, or the call into library code that failed.
    """
    target = os.path.realpath(path)
    line = None
    tb = exc.__traceback__
    while tb is not None:
        if os.path.realpath(tb.tb_frame.f_code.co_filename) == target:
            line = tb.tb_lineno
        tb = tb.tb_next
    return line
