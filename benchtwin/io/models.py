"""What the exports accept: a system as the user holds it, or a stage of its build."""

from ..components.component import Component
from ..errors import wrong_kind
from ..solver.compile import CompiledSystem
from ..solver.flatten import FlatModel, flatten
from ..solver.structure import StructuredDAE, structure


def as_model(model, what):
    """``model`` as a FlatModel or StructuredDAE for the export ``what`` (its name, for
    the message): a Component is flattened as written, a CompiledSystem gives the
    StructuredDAE it was compiled from."""
    if isinstance(model, Component):
        return flatten(model)
    if isinstance(model, CompiledSystem):
        return model.sdae
    if isinstance(model, (FlatModel, StructuredDAE)):
        return model
    raise wrong_kind(f"{what}()", "a Component, a CompiledSystem, a FlatModel or a "
                     "StructuredDAE", model)


def as_structured(model, what):
    """``model`` as a StructuredDAE: a Component or FlatModel is built as ``build()``
    builds it."""
    model = as_model(model, what)
    if isinstance(model, StructuredDAE):
        return model
    from ..solver import build
    return build(model.root).sdae if model.root is not None else structure(model)
