"""Python's cyclic garbage collector paused while a build pass runs.

A build allocates millions of small objects (symbols, equations, index
lists) that all stay alive; every full collection walks them all, so with
the collector on, the passes grow faster than linearly in model size (the
9,999-component ladder builds about 15 % faster without it). Nothing a pass
makes is garbage until it returns, so pausing loses nothing.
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
