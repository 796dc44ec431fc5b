"""Ground atoms as the executive keeps them, and unified-planning expressions as PDDL text.

An atom is a tuple of lower-case names, predicate first: ``("free", "small_box", "right")``.
unified-planning keeps them as fluent expressions; `atom_of` and `expression_of` convert.
"""

from collections.abc import Mapping

import pyparsing
from unified_planning.model import Fluent, FNode, Object

__all__ = ["Atom", "atom_of", "expression_of", "format_atom", "formula_atoms", "pddl_text"]

Atom = tuple[str, ...]
"""A ground atom: predicate name, then its arguments, all lower case."""


def format_atom(atom: Atom) -> str:
    return "(" + " ".join(atom) + ")"


def atom_of(fluent_expression: FNode) -> Atom:
    """``on-side(a, b, right)`` -> ``("on-side", "a", "b", "right")``."""
    return (fluent_expression.fluent().name,
            *(arg.object().name for arg in fluent_expression.args))


def expression_of(atom: Atom, fluents: Mapping[str, Fluent], objects: Mapping[str, Object]
                  ) -> FNode:
    return fluents[atom[0]](*(objects[name] for name in atom[1:]))


def pddl_text(expression: FNode) -> str:
    """A ground formula as PDDL, e.g. ``(not (supp box3 box4))``."""
    if expression.is_fluent_exp():
        return format_atom(atom_of(expression))
    if expression.is_object_exp():
        return expression.object().name
    if expression.is_bool_constant():
        return "(and)" if expression.bool_constant_value() else "(or)"
    heads = {"is_not": "not", "is_and": "and", "is_or": "or", "is_implies": "imply",
             "is_equals": "="}
    for test, head in heads.items():
        if getattr(expression, test)():
            return "(" + " ".join([head, *(pddl_text(arg) for arg in expression.args)]) + ")"
    return str(expression)


CONNECTIVES = frozenset({"and", "or", "not", "imply"})
QUANTIFIERS = frozenset({"exists", "forall"})


def formula_atoms(text: str) -> list[Atom]:
    """Every atom ``(predicate arg ...)`` of a PDDL formula, through connectives and
    quantifiers, lower case; a `ValueError` saying what is wrong when it is no formula.
    Reading uses pyparsing's nested expressions, as unified-planning's reader does."""
    text = " ".join(line.split(";", 1)[0] for line in text.splitlines())  # ; comments
    unclosed = text.count("(") - text.count(")")
    if unclosed > 0:
        raise ValueError(f"{unclosed} unclosed '('")
    if unclosed < 0:
        raise ValueError("unbalanced ')'")
    try:
        (formula,) = pyparsing.nested_expr().parse_string(text, parse_all=True).as_list()
    except pyparsing.ParseException as error:
        raise ValueError(f"expected one parenthesised formula ({error.msg} at column "
                         f"{error.col})") from None
    return _atoms(formula)


def _atoms(formula) -> list[Atom]:
    if isinstance(formula, str):
        raise ValueError(f"expected a parenthesised formula, found {formula!r}")
    if not formula:
        raise ValueError("empty formula ()")
    head = formula[0]
    if isinstance(head, str) and head.lower() in CONNECTIVES:
        return [atom for part in formula[1:] for atom in _atoms(part)]
    if isinstance(head, str) and head.lower() in QUANTIFIERS:
        if len(formula) != 3:
            raise ValueError(f"({head} (variables) formula) expected")
        return _atoms(formula[2])
    if any(not isinstance(part, str) for part in formula):
        raise ValueError(f"expected (predicate argument ...), found {_text(formula)}")
    return [tuple(part.lower() for part in formula)]


def _text(formula) -> str:
    if isinstance(formula, str):
        return formula
    return "(" + " ".join(_text(part) for part in formula) + ")"
