"""A small s-expression reader for PDDL goal expressions and domain headers."""

SExpr = str | list["SExpr"]


class SExprError(ValueError):
    """Unbalanced parentheses or stray text."""


def tokenize(text: str) -> list[str]:
    lines = [line.split(";", 1)[0] for line in text.splitlines()]  # PDDL comments start with ;
    return " ".join(lines).replace("(", " ( ").replace(")", " ) ").split()


def parse_sexpr(text: str) -> SExpr:
    """Parses exactly one expression; atoms are lower-cased (PDDL is case-insensitive)."""
    tokens = tokenize(text)
    if not tokens:
        raise SExprError("empty expression")
    stack: list[list[SExpr]] = [[]]
    for token in tokens:
        if token == "(":
            stack.append([])
        elif token == ")":
            if len(stack) == 1:
                raise SExprError("unbalanced ')'")
            finished = stack.pop()
            stack[-1].append(finished)
        else:
            stack[-1].append(token.lower())
    if len(stack) != 1:
        raise SExprError(f"{len(stack) - 1} unclosed '('")
    if len(stack[0]) != 1:
        raise SExprError(f"expected one expression, found {len(stack[0])}")
    return stack[0][0]


CONNECTIVES = {"and", "or", "not", "imply"}
QUANTIFIERS = {"exists", "forall"}


def goal_atoms(goal: SExpr) -> list[list[str]]:
    """Every atom `(predicate arg ...)` of a goal formula, through connectives and quantifiers."""
    if isinstance(goal, str):
        raise SExprError(f"expected a parenthesised formula, found {goal!r}")
    if not goal:
        raise SExprError("empty formula ()")
    head = goal[0]
    if head in CONNECTIVES:
        return [atom for part in goal[1:] for atom in goal_atoms(part)]
    if head in QUANTIFIERS:
        if len(goal) != 3:
            raise SExprError(f"({head} (variables) formula) expected")
        return goal_atoms(goal[2])
    if not isinstance(head, str) or any(not isinstance(arg, str) for arg in goal[1:]):
        raise SExprError(f"expected (predicate argument ...), found {render(goal)}")
    return [[str(part) for part in goal]]


def domain_predicates(domain: SExpr) -> dict[str, int]:
    """Predicate name -> arity, from a parsed `(define (domain ...) ...)`."""
    predicates: dict[str, int] = {}
    if not isinstance(domain, list):
        return predicates
    for section in domain:
        if isinstance(section, list) and section and section[0] == ":predicates":
            for declaration in section[1:]:
                if isinstance(declaration, list) and declaration:
                    arity = sum(
                        1 for part in declaration[1:] if isinstance(part, str) and part[0] == "?"
                    )
                    predicates[str(declaration[0])] = arity
    return predicates


def render(expr: SExpr) -> str:
    return expr if isinstance(expr, str) else "(" + " ".join(render(e) for e in expr) + ")"
