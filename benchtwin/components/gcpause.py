"""Python's cyclic garbage collector paused while a model is built.

A build allocates millions of small objects (symbols, declarations, equations,
index lists) that all stay alive; every full collection walks them all, so with
the collector on, the passes grow faster than linearly in model size (the
9,999-component ladder builds about 15 % faster without it). Nothing a pass or
a component's constructor makes is garbage until it returns, so pausing loses
nothing. Component constructors pause it too (see ``Component.__init_subclass__``).
"""

import functools
import gc


def gc_paused(function):
    """Decorator: run ``function`` with the cyclic collector off, restoring it after."""

    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        was_enabled = gc.isenabled()
        gc.disable()
        try:
            return function(*args, **kwargs)
        finally:
            if was_enabled:
                gc.enable()

    return wrapper
