"""The old path of :func:`bem_sheet.deprecation.renamed_keywords` (the decorator that keeps
a renamed keyword argument working), kept working for one minor version: it moved to the base
layer so that the input layer need not import the physics for it. The name resolves with a
``DeprecationWarning`` naming its new place (:func:`bem_sheet.deprecation.moved_names`)."""

from __future__ import annotations

from ..deprecation import moved_names

#: The public names of the module when it moved.
NAMES = ("renamed_keywords",)

__getattr__ = moved_names(__name__, {name: f"bem_sheet.deprecation:{name}" for name in NAMES})
