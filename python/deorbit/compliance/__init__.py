"""Disposal compliance (issue 21): verdicts, probabilities and margins of the disposal rules from a lifetime
prediction, disposal options (drag device, thrust) and their inverse sizing, and the files an operator files
(RDM, OEM, CZML, an HTML report).

* :mod:`~deorbit.compliance.rules`: the rules and their evaluation over the runs;
* :mod:`~deorbit.compliance.disposal`: the drag-device and thrust options with the project's models;
* :mod:`~deorbit.compliance.job`: one compliance assessment and its files; ``deorbit compliance``
  (:mod:`~deorbit.compliance.cli`) and the scenario kind ``compliance``.
"""

from __future__ import annotations

__all__ = ["KIND", "RULES", "assess", "evaluate"]

_LAZY = {
    "KIND": "deorbit.compliance.kind",
    "RULES": "deorbit.compliance.rules",
    "evaluate": "deorbit.compliance.rules",
    "assess": "deorbit.compliance.job",
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
