"""Hostile specs (issue 12, cases 1 and 4): let-chains, many definitions, unknown atoms, encodings, inline -f."""

from __future__ import annotations

import warnings

import pytest

from ltlplan.cli.main import main
from ltlplan.errors import SpecError
from ltlplan.spec import And, Atom, Next, Or, atoms, parse, parse_file, size, to_string
from ltlplan.spec.transform import depth
from ltlplan.spec.parser import MAX_SIZE, check_atoms

WORLD = "specs/worlds/rooms.json"


def doubling_chain(n: int) -> str:
    """The issue's spec: ``let a_i = a_{i-1} & X a_{i-1}`` n deep, then ``F a_{n-1}`` (tree size ~ 2^n)."""
    lines = ["let a0 = r1 | r2;"] + [f"let a{i} = a{i - 1} & X a{i - 1};" for i in range(1, n)] + [f"F a{n - 1}"]
    return "\n".join(lines)


def chain_size(n: int) -> int:
    """Tree size of a_{n-1}: s_0 = 3, s_i = 2 s_{i-1} + 2; plus the F."""
    s = 3
    for _ in range(1, n):
        s = 2 * s + 2
    return s + 1


@pytest.mark.parametrize("n", [25, 31])
def test_a_doubling_let_chain_is_refused_at_the_use_that_crosses_the_bound(n):
    with pytest.raises(SpecError) as info:
        parse(doubling_chain(n), source="chain.ltl")
    err = info.value
    # The first definition whose expansion exceeds MAX_SIZE: s_0 = 3, s_i = 2 s_(i-1) + 2 = 5 * 2^i - 2.
    i = next(i for i in range(n) if 5 * 2**i - 2 > MAX_SIZE)
    assert err.source == "chain.ltl" and err.line == i + 1
    line = doubling_chain(n).splitlines()[i]
    # The caret is at one of the uses of a_{i-1} in that line (the one that crosses the bound).
    assert line[err.column - 1:].startswith(f"a{i - 1}")
    assert str(err).splitlines()[-1].strip() == "^" and "too large" in err.message


def test_a_chain_within_the_bound_is_shared_and_prints_at_its_tree_size():
    f = parse(doubling_chain(10))
    assert size(f) == chain_size(10)
    text = to_string(f)
    assert parse(text) == f  # the printed tree reads back (as a tree, same formula)


def test_check_answers_the_31_deep_chain_with_a_located_error(tmp_path, capsys):
    spec = tmp_path / "chain31.ltl"
    spec.write_text(doubling_chain(31), encoding="utf-8")
    assert main(["check", str(spec)]) == 2
    err = capsys.readouterr().err
    assert f"{spec}:" in err and "too large" in err and "^" in err


def test_many_definitions_parse_to_the_substituted_formula():
    # 6,000 definitions, each used once by the next: linear in the number of definitions.
    n = 6000
    lines = [f"let m{i} = {'r1' if i == 0 else f'm{i - 1}'};" for i in range(n)] + [f"F m{n - 1}"]
    assert parse("\n".join(lines)) == parse("F r1")


def test_many_independent_definitions_each_checked_for_use_before_definition():
    n = 3000
    text = "\n".join(f"let d{i} = r{i % 4 + 1};" for i in range(n)) + "\nlet bad = d0 & late;\nlet late = r1;\nF bad & F late"
    with pytest.raises(SpecError) as info:
        parse(text)
    assert info.value.line == n + 2 and "before the end of its definition" in info.value.message  # at "let late"


def test_str_of_a_huge_shared_formula_built_in_python_fails_fast():
    f = Atom("a")
    for _ in range(60):  # 2^60 nodes as a tree, 61 objects
        f = And(f, Next(f))
    with pytest.raises(SpecError, match="nodes written out"):
        str(f)


def test_unknown_region_in_a_spec_file_is_located_for_run_and_verify(tmp_path, capsys):
    spec = tmp_path / "typo.ltl"
    spec.write_text("# a typo on line 2\nG F r1 &\n  F goall\n", encoding="utf-8")
    assert main(["run", str(spec), "--world", WORLD, "-q"]) == 2
    run_err = capsys.readouterr().err
    assert f"{spec}:3:5: 'goall' is not a region" in run_err and "did you mean 'goal'" in run_err
    assert run_err.rstrip().splitlines()[-1] == "    " + " " * 4 + "^"
    # verify rejects the same spec the same way, before looking at the plan's trajectory.
    good = tmp_path / "ok.ltl"
    good.write_text("F goal\n", encoding="utf-8")
    plan = tmp_path / "plan.json"
    assert main(["run", str(good), "--world", WORLD, "-q", "--out", str(plan)]) == 0
    capsys.readouterr()
    assert main(["verify", str(plan), "--world", WORLD, "--spec", str(spec)]) == 2
    verify_err = capsys.readouterr().err
    assert verify_err.replace("ltlplan verify", "ltlplan run") == run_err


def test_check_atoms_points_at_the_first_use_and_ignores_let_names():
    text = "let home2 = r1;\nF home2 & G !hazrd"
    f = parse(text, source="s.ltl")
    with pytest.raises(SpecError) as info:
        check_atoms(text, f, {"r1", "hazard"}, source="s.ltl")
    assert (info.value.line, info.value.column) == (2, 14) and "'hazrd'" in info.value.message
    check_atoms(text, f, {"r1", "hazrd"})  # no error when every atom is a region


def test_spec_files_with_crlf_and_a_byte_order_mark_read_like_plain_ones(tmp_path):
    plain = "let rooms = r1 | r2;\n# comment\nG F rooms & G !hazard\n"
    path = tmp_path / "crlf.ltl"
    path.write_bytes(b"\xef\xbb\xbf" + plain.replace("\n", "\r\n").encode())
    assert parse_file(path) == parse(plain)


def test_crlf_spec_errors_keep_their_line_and_column(tmp_path):
    path = tmp_path / "bad.ltl"
    path.write_bytes(b"F r1 &\r\n  G ( r2\r\n")
    with pytest.raises(SpecError) as info:
        parse_file(path)
    assert (info.value.line, info.value.column) == (2, 5) and "never closed" in info.value.message


def test_a_latin1_spec_file_is_a_located_error(tmp_path):
    path = tmp_path / "latin.ltl"
    path.write_bytes(b"G F r1\nF caf\xe9\n")
    with pytest.raises(SpecError) as info:
        parse_file(path)
    assert (info.value.source, info.value.line, info.value.column) == (str(path), 2, 6)
    assert "not UTF-8" in info.value.message


def test_check_f_and_F_in_spot_convention(tmp_path, capsys):
    spec = tmp_path / "a.ltl"
    spec.write_text("F goal", encoding="utf-8")
    assert main(["check", "-f", "G F r1 & G !hazard", "-F", str(spec)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "-f: G(F r1 & !hazard)" and f"{spec}: F goal" in out
    assert main(["check", "-f", "G F (r1"]) == 2
    assert "ltlplan check: error: -f:1:5: unbalanced parenthesis" in capsys.readouterr().err
    assert main(["check"]) == 2  # nothing to check is a usage error


def test_run_accepts_f_beside_the_spec_argument(tmp_path, capsys):
    plan = tmp_path / "p.json"
    assert main(["run", "-f", "F goal", "--world", WORLD, "-q", "--out", str(plan)]) == 0
    assert capsys.readouterr().out.startswith("status: sat")
    assert main(["run", "specs/reach_avoid.ltl", "-f", "F goal", "--world", WORLD]) == 2  # two specs
    assert "exactly one spec" in capsys.readouterr().err


def test_check_nnf_of_nested_equivalences_does_not_print_an_exponential_formula(capsys):
    text = " <-> ".join(f"p{i}" for i in range(40))  # right-nested: NNF has ~2^40 nodes as a tree
    assert main(["check", "--nnf", "-f", text]) == 0
    out = capsys.readouterr().out
    assert "too large to print" in out and len(out) < 10_000


def test_parsed_atoms_of_definitions_are_the_regions_only():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        f = parse("let x = r1 | r2; let y = x & X x; F y & G !hazard")
    assert atoms(f) == {"r1", "r2", "hazard"}
    assert f == parse("F((r1 | r2) & X(r1 | r2)) & G !hazard")
    assert isinstance(f.left.arg.left, Or)


def test_a_spec_with_too_many_tokens_is_refused_at_the_first_token_over_the_limit():
    from ltlplan.spec.parser import MAX_TOKENS

    text = "a & " * MAX_TOKENS + "a"
    with pytest.raises(SpecError) as info:
        parse(text, source="long.ltl")
    err = info.value
    assert (err.line, err.column) == (1, 2 * MAX_TOKENS + 1) and "too long" in err.message
    context, caret = str(err).splitlines()[1:]
    assert len(context) < 120 and context[caret.index("^")] == "a"  # a window of the line, caret on the token


def test_the_caret_stays_under_the_fault_in_a_long_line():
    text = "a " * 80 + "@ b"
    with pytest.raises(SpecError) as info:
        parse(text)
    context, caret = str(info.value).splitlines()[1:]
    assert context.startswith("    ...") and context[caret.index("^")] == "@"


def test_a_definition_chain_too_deep_is_located_at_the_use_in_the_formula():
    from ltlplan.spec.parser import MAX_DEPTH

    lines = ["let m0 = r1;"] + [f"let m{i} = r2 | m{i - 1};" for i in range(1, 300)] + ["F m299"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(SpecError) as info:
            parse("\n".join(lines), source="deep.ltl")
        err = info.value
        # m_i is i + 1 deep; F m299 is 301 deep. Unused deep definitions are fine (they cost nothing).
        assert (err.line, err.column) == (301, 3) and "the formula is nested 301 levels deep" in err.message
        assert "this use of 'm299' is 300 deep" in err.message
        assert depth(parse("\n".join(lines[:-1] + [f"F m{MAX_DEPTH - 2}"]))) == MAX_DEPTH
