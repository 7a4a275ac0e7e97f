"""Turn a parser failure into a specific, located :class:`~ltlplan.errors.SpecError`.

The LALR parser stops at the first token that cannot continue the spec.  That
token and the one before it say what went wrong: an operator with no operand,
an unbalanced parenthesis, two operands with no operator between them, an empty
spec.  When either token comes from an unquoted word that Spot's lexing cut
into operators (``GUARD`` is ``G U ARD``), the message suggests quoting it.
"""

from __future__ import annotations

from lark import Token
from lark.exceptions import UnexpectedInput

from ltlplan.errors import SpecError
from ltlplan.spec.lexer import BINARY, OPERAND_END, OPERAND_START, UNARY, Source, SplitWord, split_words
from ltlplan.spec.printer import quote_atom

_OPERAND_NAMES = {"ATOM": "atom", "QATOM": "atom", "TRUE": "constant", "FALSE": "constant"}


def _show(tok: Token | None) -> str:
    if tok is None or tok.type == "$END":
        return "the end of the spec"
    kind = _OPERAND_NAMES.get(tok.type)
    return f"{kind} '{tok}'" if kind else f"'{tok}'"


def looks_like_a_name(word: SplitWord) -> bool:
    """Whether a split word reads like a capitalised name (``Goal``, ``Xray``), not an idiom (``GFp0``)."""
    first, *rest = word.tokens
    return (
        len(str(first)) == 1
        and len(rest) == 1
        and rest[0].type == "ATOM"
        and word.text.isalpha()
        and len(str(rest[0])) >= 3
    )


def _unmatched(tokens: list[Token], upto: int) -> tuple[Token | None, list[Token]]:
    """(first ')' without a '(' among tokens[:upto+1], the '(' still open before ``upto``)."""
    stack: list[Token] = []
    for tok in tokens[: upto + 1]:
        if tok.type == "LPAR":
            stack.append(tok)
        elif tok.type == "RPAR":
            if not stack:
                return tok, stack
            stack.pop()
    return None, stack


def _definition_name(tokens: list[Token], upto: int) -> Token | None:
    """The name of the let-definition that token ``upto`` is inside, if any."""
    for i in range(upto - 1, -1, -1):
        if tokens[i].type == "SEMI":
            return None
        if tokens[i].type == "LET":
            return tokens[i + 1]
    return None


def _classify(tokens: list[Token], i: int, tok: Token | None) -> tuple[str, Token | None]:
    """(message, token to point at) for a parse that failed at tokens[i] (i == len: the end)."""
    prev = tokens[i - 1] if i > 0 else None
    kind = tok.type if tok is not None else "$END"
    pkind = prev.type if prev is not None else None
    stray, open_parens = _unmatched(tokens, i if tok is not None else len(tokens) - 1)
    in_definition = _definition_name(tokens, i)

    if kind == "RPAR" and stray is tok:
        return "unbalanced parenthesis: this ')' has no matching '('", tok
    if prev is None and kind == "$END":
        return "empty spec: there is no formula (only blanks and comments)", None
    if kind in BINARY and pkind in BINARY:
        return f"missing operand between '{prev}' and '{tok}'", tok
    if kind not in OPERAND_START:
        # Something that cannot start an operand, where one is needed.
        if pkind in BINARY:
            return f"dangling binary operator '{prev}': missing its right operand (found {_show(tok)})", prev
        if pkind in UNARY:
            return f"missing operand after '{prev}' (found {_show(tok)})", prev
        if pkind == "LPAR" and kind == "RPAR":
            return "missing operand: empty parentheses", tok
        if pkind == "DEFINE":
            return f"missing formula after '{in_definition} =' in the let-definition", prev
        if pkind == "SEMI" and kind == "$END":
            return "missing formula: the let-definitions must be followed by the formula of the spec", prev
    if kind in BINARY:
        if pkind in (None, "LPAR", "DEFINE", "SEMI"):
            return f"binary operator '{tok}' is missing its left operand", tok
    if kind in ("POST_NEG", "POST_POS"):
        return f"'{tok}' must directly follow an atom (as in a{tok})", tok
    if kind == "$END" and open_parens:
        return "unbalanced parenthesis: this '(' is never closed", open_parens[-1]
    if kind == "$END" and i >= 2 and tokens[i - 2].type == "LET":
        return f"incomplete let-definition of '{in_definition}': write let NAME = FORMULA;", in_definition
    if in_definition is not None and pkind in OPERAND_END and (kind in OPERAND_START or kind in ("$END", "LET")):
        return (
            f"missing ';' at the end of the definition of '{in_definition}' (before {_show(tok)})",
            tok if tok is not None else prev,
        )
    if pkind == "ATOM" and i >= 2 and tokens[i - 2].type == "LET" and kind != "DEFINE":
        return f"missing '=' after 'let {prev}'", tok
    if kind in OPERAND_START and pkind in OPERAND_END:
        return f"missing operator between {_show(prev)} and {_show(tok)}", tok
    if kind == "SEMI":
        return "';' ends a let-definition, but there is no 'let' before it", tok
    if kind == "$END":
        return "unexpected end of the spec", prev
    return f"unexpected {_show(tok)}", tok


def diagnose(src: Source, tokens: list[Token], err: UnexpectedInput) -> SpecError:
    """The SpecError for a parse of ``tokens`` that failed with ``err``."""
    tok = getattr(err, "token", None)
    if tok is not None and tok.type == "$END":
        tok = None
    i = next((k for k, t in enumerate(tokens) if t is tok), len(tokens)) if tok is not None else len(tokens)
    message, at = _classify(tokens, i, tok if i < len(tokens) else None)
    near = {id(t) for t in tokens[max(0, i - 1) : i + 1]}
    for word in split_words(src, tokens):
        if any(id(t) in near for t in word.tokens):
            message += (
                f"; note: {word.text} reads as {word.reading} (a leading F, G or X is an operator "
                f"unless a digit follows): if {word.text} is a region name, quote it: {quote_atom(word.text)}"
            )
            break
    return src.error(message, at.start_pos if at is not None else 0)


__all__ = ["diagnose", "looks_like_a_name"]
