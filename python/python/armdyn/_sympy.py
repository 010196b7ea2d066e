"""SymPy matrices of `armdyn.ClosedForm` (`Model.symbolic`), read from its JSON document.

The document holds every expression as a string in SymPy syntax over the variables q1.., qd1..,
qdd1.. and the parameters (with their values in the model); SymPy is an optional extra,
`pip install "./python[symbolic]"`. Without it the quantities stay strings.
"""

from typing import Any, Dict


def _sympy():
    try:
        import sympy
    except ImportError as e:  # the optional extra
        raise ImportError(
            'SymPy is not installed: pip install sympy (or pip install "./python[symbolic]"); '
            "ClosedForm.text, .latex, .json, .expressions and .code(...) work without it"
        ) from e
    return sympy


def _names(doc: Dict[str, Any]):
    sympy = _sympy()
    var = {name: sympy.Symbol(name, real=True) for kind in ("q", "qd", "qdd") for name in doc["variables"][kind]}
    par = {name: sympy.Symbol(name, real=True) for name in doc["parameters"]}
    return sympy, var, par


def _read(sympy, names, key, value):
    rows = value if key in ("M", "C") else [[x] for x in value]
    return sympy.Matrix([[sympy.sympify(x, locals=names) for x in row] for row in rows])


def matrices(doc: Dict[str, Any]) -> Dict[str, Any]:
    """{"M", "C", "g", "tau"} (those in the document) as SymPy matrices, and the symbols:
    "q", "qd", "qdd" (lists) and "parameters" (name → symbol)."""
    sympy, var, par = _names(doc)
    names = {**var, **par, "sign": sympy.sign}
    out: Dict[str, Any] = {key: _read(sympy, names, key, doc[key]) for key in ("M", "C", "g", "tau") if key in doc}
    for kind in ("q", "qd", "qdd"):
        out[kind] = [var[n] for n in doc["variables"][kind]]
    out["parameters"] = par
    return out


def quantity(doc: Dict[str, Any], key: str) -> Any:
    """One quantity as a SymPy matrix, or as its strings when SymPy is not installed; None when
    the document does not hold it."""
    if key not in doc:
        return None
    try:
        sympy, var, par = _names(doc)
    except ImportError:
        return doc[key]
    return _read(sympy, {**var, **par, "sign": sympy.sign}, key, doc[key])
