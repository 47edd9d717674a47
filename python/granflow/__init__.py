"""granflow: Savage (1998) slow dense granular flow from Python (issue 14, first part).

Batch-first: every function takes a scalar or a numpy array and returns floats or arrays.
Errors are granflow.Error, a ValueError carrying key, value and allowed (None where a C++ error
has no such field) and kind ("BadInput", "NoConvergence", "BadTable", "Output", "General").
"""
from ._granflow import Error, coefficients, closures, find_table, find_full_table

__all__ = ["Error", "coefficients", "closures", "find_table", "find_full_table"]
