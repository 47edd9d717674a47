"""granflow: Savage (1998) slow dense granular flow from Python (issue 14).

Batch-first: the runtime's functions take a scalar or a numpy array and return floats or arrays.
The solvers take a scene (a TOML file, or None for the defaults) and `set`, a dict of scene keys
({"chute.half_width_d": 20}), as --set does on the command line; `sweep` runs a grid of cases on
every core and returns the columns of sweep.csv as numpy arrays (docs/python.md).
Errors are granflow.Error, a ValueError carrying key, value and allowed (None where a C++ error
has no such field) and kind ("BadInput", "NoConvergence", "BadTable", "Output", "General").
"""
from ._granflow import (ChuteResult, Error, ShearResult, Table, chute, closures, coefficients, find_full_table,
                        find_table, full_average, shear, sweep)

__all__ = ["ChuteResult", "Error", "ShearResult", "Table", "chute", "closures", "coefficients", "find_full_table",
           "find_table", "full_average", "shear", "sweep"]
