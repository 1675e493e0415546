"""Sparse regression of an unnamed term (placeholder)."""


def unnamed_term(workflow, current):
    return None
